//! Any text as a CSV table: parse, build 1-D tables over the first two columns with both
//! `Outside` modes and evaluate them; errors are fine, panics are not.
#![no_main]

use libfuzzer_sys::fuzz_target;
use rocketsim_core::table::{CsvTable, Outside, Table2};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(table) = CsvTable::parse("fuzz.csv", text) else {
        return;
    };
    let _ = table.column("no such column");
    let x_col = table.headers[0].clone();
    let y_col = table.headers.get(1).unwrap_or(&table.headers[0]).clone();
    for outside in [Outside::Clamp, Outside::Error] {
        let Ok(t) = table.table1(&x_col, &y_col, outside) else {
            continue;
        };
        let (lo, hi) = t.range();
        let mid = 0.5 * (lo + hi);
        for x in [
            lo,
            hi,
            mid,
            lo - 1.0,
            hi + 1.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MIN,
            f64::MAX,
            0.0,
        ] {
            let _ = t.eval(x);
            let _ = t.eval_clamped(x);
        }
        let _ = t.nodes_between(lo, hi).count();
    }
    if table.headers.len() >= 3 {
        let (a, b, c) = (&table.headers[0], &table.headers[1], &table.headers[2]);
        for outside in [Outside::Clamp, Outside::Error] {
            if let Ok(t2) = Table2::from_long(&table, a, b, c, outside) {
                for (x, y) in [(0.0, 0.0), (f64::NAN, 1.0), (1e300, -1e300)] {
                    let _ = t2.eval(x, y);
                }
            }
        }
    }
});
