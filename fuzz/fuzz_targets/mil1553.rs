//! Any bytes as 1553 words and fields: every decoder and constructor refuses or accepts,
//! and never panics.
#![no_main]

use libfuzzer_sys::fuzz_target;
use rocketsim_core::bus::{
    CommandWord, ModeCode, StatusWord, Transfer, TransferFormat, Word, WordKind,
};

/// Reads little-endian integers from the input, zero-padded at the end.
struct Bytes<'a>(&'a [u8]);

impl Bytes<'_> {
    fn take<const N: usize>(&mut self) -> [u8; N] {
        let mut out = [0u8; N];
        let n = N.min(self.0.len());
        out[..n].copy_from_slice(&self.0[..n]);
        self.0 = &self.0[n..];
        out
    }
    fn u8(&mut self) -> u8 {
        self.take::<1>()[0]
    }
    fn u16(&mut self) -> u16 {
        u16::from_le_bytes(self.take())
    }
    fn u64(&mut self) -> u64 {
        u64::from_le_bytes(self.take())
    }
}

fuzz_target!(|data: &[u8]| {
    let mut b = Bytes(data);
    // The raw decoders.
    let levels = b.u64();
    let _ = Word::from_manchester(levels);
    // Also with bits 63-40 clear, so that the sync/Manchester/parity checks are reached.
    if let Ok(w) = Word::from_manchester(levels & ((1 << Word::HALF_BITS) - 1)) {
        assert_eq!(Word::from_manchester(w.manchester()), Ok(w));
    }
    let flags = b.u8();
    let kind = if flags & 1 == 0 {
        WordKind::CommandStatus
    } else {
        WordKind::Data
    };
    let bits = b.u16();
    let _ = Word::from_parts(kind, bits, flags & 2 != 0);
    let _ = ModeCode::from_code(b.u8());

    // Words decoded into commands and statuses.
    let word = Word { kind, bits };
    let _ = StatusWord::decode(word);
    let _ = CommandWord::decode(word);
    let command = CommandWord::decode(Word::command_status(bits)).expect("every pattern decodes");
    let second = CommandWord::decode(Word::command_status(b.u16())).expect("decodes");

    // Commands with raw fields, possibly out of range.
    let raw = CommandWord {
        rt: b.u8(),
        transmit: flags & 4 != 0,
        subaddress: b.u8(),
        count: b.u8(),
    };
    let status_of = |rt: u8, s: u16| {
        let mut st = StatusWord::decode(Word::command_status(s & !(0b111 << 5)))
            .expect("reserved bits cleared");
        st.rt = rt;
        st
    };
    let mut statuses = Vec::new();
    let n_status = usize::from((flags >> 3) & 3);
    for _ in 0..n_status {
        let rt = if flags & 0x20 != 0 {
            b.u8()
        } else {
            b.u8() & 31
        };
        statuses.push(status_of(rt, b.u16()));
    }
    let n_data = usize::from(b.u8() % 40);
    let data_words: Vec<u16> = (0..n_data).map(|_| b.u16()).collect();

    for (first, second) in [
        (command, None),
        (command, Some(second)),
        (raw, None),
        (raw, Some(second)),
        (command, Some(raw)),
    ] {
        let _ = TransferFormat::of(&first, second.as_ref());
        let _ = raw.encode();
        let _ = raw.word_count();
        let _ = raw.mode_code();
        if let Ok(t) = Transfer::new(first, second, data_words.clone(), statuses.clone()) {
            let _ = t.duration_us(&Default::default());
            for w in t.words_on_wire() {
                assert_eq!(Word::from_manchester(w.manchester()), Ok(*w));
            }
        }
        // And with the counts the format needs, so that the deeper checks are reached.
        if let Ok(format) = TransferFormat::of(&first, second.as_ref()) {
            let n = match first.mode_code() {
                Some(code) => usize::from(code.data_word().is_some()),
                None => first.word_count().unwrap_or(0),
            };
            let data: Vec<u16> = (0..n).map(|i| i as u16 ^ bits).collect();
            let mut st = statuses.clone();
            st.resize(format.status_count(), status_of(first.rt, 0));
            let _ = Transfer::new(first, second, data, st);
        }
    }
});
