//! Resolution and validation of the buses' declared messages (`[[buses.NAME.messages]]`, the
//! interface control document), or, where none are declared, the default layout.

use super::Ctx;
use crate::bus::icd::{Dimension, FieldDecl, MessageDecl, PayloadKind, default_layout};
use crate::bus::{FixedPoint, link458::MAX_PAYLOAD};
use crate::model::network::{
    ID_BOOSTER_COMMAND, Role, SA_IMU, SA_SEQUENCER, SA_SERVO_COMMAND, SA_SERVO_MEASURED, Scaling,
    TerminalDecl,
};
use crate::model::schema::MessageSpec;

/// The `[scaling]` of a payload's values of each dimension in the default layout.
fn default_scale(kind: PayloadKind, sc: &Scaling) -> impl Fn(Dimension) -> FixedPoint {
    let sc = *sc;
    move |d| match (kind, d) {
        (PayloadKind::ImuIncrements, Dimension::Velocity) => sc.delta_v,
        (PayloadKind::ImuIncrements, _) => sc.delta_theta,
        (_, Dimension::Length) => sc.height,
        _ => sc.gimbal,
    }
}

/// What a terminal of `role` exchanges, with the default subaddresses.
fn role_kinds(role: &Role) -> &'static [(PayloadKind, u8)] {
    match role {
        Role::Imu(_) => &[(PayloadKind::ImuIncrements, SA_IMU)],
        Role::Servo(_) => &[
            (PayloadKind::ServoCommands, SA_SERVO_COMMAND),
            (PayloadKind::ServoMeasured, SA_SERVO_MEASURED),
        ],
        Role::Sequencer => &[(PayloadKind::Sequencer, SA_SEQUENCER)],
    }
}

fn engines_of(role: &Role, engine_names: &[String]) -> Vec<String> {
    match role {
        Role::Servo(es) => es.iter().map(|&e| engine_names[e].clone()).collect(),
        _ => Vec::new(),
    }
}

/// A message's fields and its word count, checked against its payload's slots.
fn fields(
    cx: &mut Ctx,
    mkey: &str,
    spec: &MessageSpec,
    kind: PayloadKind,
    engines: &[String],
    max_words: usize,
) -> (Vec<FieldDecl>, usize) {
    let slots = kind.slots(engines);
    let mut out: Vec<FieldDecl> = Vec::new();
    let mut used: Vec<Option<usize>> = vec![None; slots.len()];
    for (j, f) in spec.fields.iter().enumerate() {
        let fkey = format!("{mkey}.fields[{j}]");
        let Some(slot) = slots.iter().position(|(n, _)| *n == f.name) else {
            let names: Vec<&str> = slots.iter().map(|(n, _)| n.as_str()).collect();
            cx.err(
                &format!("{fkey}.name"),
                format!(
                    "`{}` is not a value of a `{}` message (its values: {})",
                    f.name,
                    kind.name(),
                    names.join(", ")
                ),
            );
            continue;
        };
        if let Some(other) = used[slot] {
            cx.err(
                &format!("{fkey}.name"),
                format!("`{}` is already field {other}", f.name),
            );
        }
        used[slot] = Some(j);
        let [msb, lsb_bit] = f.bits.unwrap_or([15, 0]);
        if msb > 15 || lsb_bit > msb {
            cx.err(
                &format!("{fkey}.bits"),
                format!(
                    "[{msb}, {lsb_bit}] does not fit a 16-bit word: give [msb, lsb] with 15 >= msb >= lsb >= 0"
                ),
            );
            continue;
        }
        if f.word >= max_words {
            cx.err(
                &format!("{fkey}.word"),
                format!(
                    "word {} is past the largest message of {max_words} data words (words count from 0)",
                    f.word
                ),
            );
            continue;
        }
        let dim = slots[slot].1;
        let Some(unit_si) = dim.to_si(&f.unit) else {
            let units: Vec<&str> = dim.units().iter().map(|(u, _)| *u).collect();
            cx.err(
                &format!("{fkey}.unit"),
                format!(
                    "`{}` is not a unit of `{}` (valid: {})",
                    f.unit,
                    f.name,
                    units.join(", ")
                ),
            );
            continue;
        };
        let scale = FixedPoint {
            lsb: f.lsb,
            signed: f.signed,
            bits: msb - lsb_bit + 1,
        };
        if let Err(e) = scale.validate() {
            cx.err(&format!("{fkey}.lsb"), format!("{e}"));
        }
        let mask = |x: &FieldDecl| ((1u32 << x.scale.bits) - 1) << x.shift;
        let field = FieldDecl {
            name: f.name.clone(),
            slot,
            word: f.word,
            shift: lsb_bit,
            scale,
            unit: f.unit.clone(),
            unit_si,
        };
        if let Some(o) = out
            .iter()
            .find(|o| o.word == field.word && mask(o) & mask(&field) != 0)
        {
            cx.err(
                &format!("{fkey}.bits"),
                format!("overlaps field `{}` in word {}", o.name, field.word),
            );
        }
        out.push(field);
    }
    let missing: Vec<&str> = slots
        .iter()
        .zip(&used)
        .filter(|(_, u)| u.is_none())
        .map(|((n, _), _)| n.as_str())
        .collect();
    if !missing.is_empty() {
        cx.err(
            &format!("{mkey}.fields"),
            format!(
                "a `{}` message carries every value of its payload: missing {}",
                kind.name(),
                missing.join(", ")
            ),
        );
    }
    let last = out.iter().map(|f| f.word + 1).max().unwrap_or(1);
    let words = spec.words.unwrap_or(last);
    if words < last || words == 0 || words > max_words {
        cx.err(
            &format!("{mkey}.words"),
            format!(
                "{words} data words: the fields need {last}, and a message has 1..={max_words}"
            ),
        );
    }
    (out, words.clamp(1, max_words))
}

/// The 1553B bus's messages: the declared ones (`specs`), or the default layout of each
/// terminal's role.
#[allow(clippy::too_many_arguments)]
pub(super) fn mil1553_messages(
    cx: &mut Ctx,
    key: &str,
    specs: &[MessageSpec],
    terminals: &[TerminalDecl],
    engine_names: &[String],
    scaling: &Scaling,
    minor_frames: usize,
    minor_frame_s: f64,
) -> Vec<MessageDecl> {
    if specs.is_empty() {
        return terminals
            .iter()
            .enumerate()
            .flat_map(|(i, t)| {
                let engines = engines_of(&t.role, engine_names);
                role_kinds(&t.role)
                    .iter()
                    .map(|&(kind, sa)| MessageDecl {
                        name: format!("{}.{}", t.name, kind.name()),
                        kind,
                        terminal: i,
                        subaddress: sa,
                        words: kind.slots(&engines).len().max(1),
                        fields: default_layout(kind, &engines, default_scale(kind, scaling)),
                        every: t.every,
                        offset: t.offset,
                    })
                    .collect::<Vec<_>>()
            })
            .collect();
    }
    let names: Vec<String> = terminals.iter().map(|t| t.name.clone()).collect();
    let mut out: Vec<MessageDecl> = Vec::new();
    let mut keys: Vec<String> = Vec::new();
    for (j, spec) in specs.iter().enumerate() {
        let mkey = format!("{key}.messages[{j}]");
        if spec.id.is_some() {
            cx.err(
                &format!("{mkey}.id"),
                "belongs to a `serial-458` bus's message",
            );
        }
        let Some(kind) = PayloadKind::parse(&spec.payload) else {
            cx.err(
                &format!("{mkey}.payload"),
                format!(
                    "unknown payload `{}`: one of {}",
                    spec.payload,
                    PayloadKind::NAMES[..4].join(", ")
                ),
            );
            continue;
        };
        let Some(tname) = &spec.terminal else {
            cx.err(&mkey, "a 1553B message names its `terminal`");
            continue;
        };
        let Some(i) = cx.lookup(&format!("{mkey}.terminal"), tname, "terminal", &names) else {
            continue;
        };
        let t = &terminals[i];
        if !role_kinds(&t.role).iter().any(|(k, _)| *k == kind) {
            let valid: Vec<&str> = role_kinds(&t.role).iter().map(|(k, _)| k.name()).collect();
            cx.err(
                &format!("{mkey}.payload"),
                format!(
                    "terminal `{tname}` does not exchange `{}` (it exchanges {})",
                    kind.name(),
                    valid.join(", ")
                ),
            );
            continue;
        };
        let want = if kind.rt_transmits() {
            "rt-to-bc"
        } else {
            "bc-to-rt"
        };
        match spec.direction.as_deref() {
            Some(d) if d == want => {}
            Some(d @ ("rt-to-bc" | "bc-to-rt")) => cx.err(
                &format!("{mkey}.direction"),
                format!("a `{}` message is {want}, not {d}", kind.name()),
            ),
            Some(d) => cx.err(
                &format!("{mkey}.direction"),
                format!("unknown direction `{d}`: bc-to-rt or rt-to-bc"),
            ),
            None => cx.err(&mkey, format!("give its `direction` ({want})")),
        }
        let sa = spec.subaddress.unwrap_or(0);
        if !(1..=30).contains(&sa) {
            cx.err(
                &format!("{mkey}.subaddress"),
                format!(
                    "subaddress {sa}: valid is 1..=30 (0 and 31 are mode codes){}",
                    if spec.subaddress.is_none() {
                        ", and it is required"
                    } else {
                        ""
                    }
                ),
            );
        }
        let (mut every, mut offset) = (t.every, t.offset);
        if let Some(rate) = spec.rate_hz {
            if kind == PayloadKind::Sequencer {
                cx.err(
                    &format!("{mkey}.rate_hz"),
                    "the sequencer's message goes when the sequence commands, at no rate",
                );
            } else {
                let n = 1.0 / (rate * minor_frame_s);
                let whole = n.round();
                let fits = rate > 0.0
                    && n.is_finite()
                    && whole >= 1.0
                    && (n - whole).abs() < 1e-6 * whole
                    && minor_frames.is_multiple_of(whole as usize);
                if !fits {
                    cx.err(
                        &format!("{mkey}.rate_hz"),
                        format!(
                            "{rate} Hz is not the computer's {:.6} Hz over a whole number of minor frames that divides the major frame of {minor_frames}",
                            1.0 / minor_frame_s
                        ),
                    );
                } else {
                    every = whole as usize;
                }
            }
        }
        if let Some(o) = spec.offset {
            offset = o;
        }
        if offset >= every.max(1) {
            cx.err(
                &format!("{mkey}.offset"),
                format!("must be below its {every} minor frames between sends (got {offset})"),
            );
        }
        let engines = engines_of(&t.role, engine_names);
        let (fields, words) = fields(cx, &mkey, spec, kind, &engines, 32);
        let m = MessageDecl {
            name: spec.name.clone(),
            kind,
            terminal: i,
            subaddress: sa,
            words,
            fields,
            every,
            offset,
        };
        if let Some((o, ok)) = out.iter().zip(&keys).find(|(o, _)| {
            terminals[o.terminal].rt == t.rt
                && o.subaddress == sa
                && o.kind.rt_transmits() == kind.rt_transmits()
        }) {
            cx.err(
                &format!("{mkey}.subaddress"),
                format!(
                    "RT {} subaddress {sa} {want} is already message `{}` ({ok})",
                    t.rt, o.name
                ),
            );
        } else if let Some(o) = out.iter().find(|o| o.terminal == i && o.kind == kind) {
            cx.err(
                &format!("{mkey}.payload"),
                format!(
                    "terminal `{tname}` already has a `{}` message, `{}`",
                    kind.name(),
                    o.name
                ),
            );
        }
        if let Some(o) = out.iter().find(|o| o.name == m.name) {
            cx.err(
                &format!("{mkey}.name"),
                format!("a second message named `{}`", o.name),
            );
        }
        out.push(m);
        keys.push(mkey);
    }
    for (i, t) in terminals.iter().enumerate() {
        for (kind, _) in role_kinds(&t.role) {
            if !out.iter().any(|m| m.terminal == i && m.kind == *kind) {
                cx.err(
                    &format!("{key}.messages"),
                    format!(
                        "terminal `{}` has no `{}` message: once a bus declares its messages, it declares them all",
                        t.name,
                        kind.name()
                    ),
                );
            }
        }
    }
    // The traffic in the order the bus controller runs it: terminal by terminal.
    out.sort_by_key(|m| m.terminal);
    out
}

/// The 458 link's message: the declared one, or the default layout.
pub(super) fn link458_message(
    cx: &mut Ctx,
    key: &str,
    specs: &[MessageSpec],
    engines: &[String],
    scaling: &Scaling,
) -> MessageDecl {
    let kind = PayloadKind::BoosterCommands;
    let default = || MessageDecl {
        name: "booster-commands".into(),
        kind,
        terminal: 0,
        subaddress: ID_BOOSTER_COMMAND,
        words: kind.slots(engines).len(),
        fields: default_layout(kind, engines, default_scale(kind, scaling)),
        every: 1,
        offset: 0,
    };
    let Some(spec) = specs.first() else {
        return default();
    };
    if specs.len() > 1 {
        cx.err(
            &format!("{key}.messages[1]"),
            "a 458 link carries one message, the boosters' `booster-commands`",
        );
    }
    let mkey = format!("{key}.messages[0]");
    for (k, given) in [
        ("terminal", spec.terminal.is_some()),
        ("subaddress", spec.subaddress.is_some()),
        ("direction", spec.direction.is_some()),
        ("rate_hz", spec.rate_hz.is_some()),
        ("offset", spec.offset.is_some()),
    ] {
        if given {
            cx.err(
                &format!("{mkey}.{k}"),
                "belongs to a 1553B message (a 458 frame goes every computer cycle)",
            );
        }
    }
    if PayloadKind::parse(&spec.payload) != Some(kind) {
        cx.err(
            &format!("{mkey}.payload"),
            format!(
                "`{}`: a 458 link's message is `booster-commands`",
                spec.payload
            ),
        );
    }
    let Some(id) = spec.id else {
        cx.err(&mkey, "a 458 message names its frame `id`");
        return default();
    };
    let (fields, words) = fields(cx, &mkey, spec, kind, engines, MAX_PAYLOAD / 2);
    MessageDecl {
        name: spec.name.clone(),
        kind,
        terminal: 0,
        subaddress: id,
        words,
        fields,
        every: 1,
        offset: 0,
    }
}
