//! Any bytes as 458 frames: `Frame::decode` of the whole input, and a `FrameReader` fed the
//! input in chunks (split points from the first byte), drained after every push; errors are
//! fine, panics are not, and whatever decodes re-encodes to the same bytes.
#![no_main]

use libfuzzer_sys::fuzz_target;
use rocketsim_core::bus::{Frame, FrameReader};

fuzz_target!(|data: &[u8]| {
    if let Ok(frame) = Frame::decode(data) {
        assert_eq!(frame.encode().expect("a decoded frame encodes"), data);
    }
    let Some((&split, rest)) = data.split_first() else {
        return;
    };
    // Chunk lengths cycle through 1..=8 values taken from the split byte (0 → one push).
    let mut reader = FrameReader::new();
    let mut bytes = rest;
    let mut k = 0u32;
    let mut frames = 0usize;
    while !bytes.is_empty() {
        let n = if split == 0 {
            bytes.len()
        } else {
            let step = usize::from((split.rotate_left(k) & 0x0F) + 1);
            step.min(bytes.len())
        };
        k += 1;
        reader.push(&bytes[..n]);
        bytes = &bytes[n..];
        let mut guard = 0;
        while let Some(result) = reader.next_frame() {
            if let Ok(frame) = result {
                assert!(frame.wire_len() <= 265);
                frames += 1;
            }
            guard += 1;
            assert!(guard <= rest.len() + 1, "next_frame does not make progress");
        }
    }
    assert!(reader.buffered() <= rest.len());
    assert!(reader.discarded() <= rest.len());
    let _ = frames;
});
