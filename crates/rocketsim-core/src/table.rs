//! Tabulated data: CSV tables whose headers carry units, and 1-D / 2-D linear interpolation.
//!
//! Every table is checked when it is read (numbers everywhere, no NaN, full rows, strictly
//! increasing axes) so that a bad table is refused before a flight starts, with the file, the
//! line and the column in the message.

use crate::error::InputError;

thread_local! {
    /// The CSV parser of this thread: its transition table is built once, not once per table
    /// (building it was a quarter of the start-up's instructions, with 13 tables).
    static PARSER: std::cell::RefCell<csv_core::Reader> =
        std::cell::RefCell::new(csv_core::ReaderBuilder::new().comment(Some(b'#')).build());
}

/// Runs `f` with this thread's parser, reset (a fresh one if it is already in use).
fn with_parser<R>(f: impl FnOnce(&mut csv_core::Reader) -> R) -> R {
    PARSER.with(|p| match p.try_borrow_mut() {
        Ok(mut parser) => {
            parser.reset();
            f(&mut parser)
        }
        Err(_) => f(&mut csv_core::ReaderBuilder::new().comment(Some(b'#')).build()),
    })
}

/// The records of a CSV text, one at a time, into buffers reused from row to row. Lines
/// starting with `#` are comments, blank lines are skipped, a leading UTF-8 BOM is dropped,
/// and rows may have any number of fields.
struct Records<'p, 't> {
    parser: &'p mut csv_core::Reader,
    input: &'t [u8],
    bytes: Vec<u8>,
    ends: Vec<usize>,
}

/// The fields of one record.
struct Fields<'r> {
    text: &'r str,
    ends: &'r [usize],
}

impl Fields<'_> {
    fn len(&self) -> usize {
        self.ends.len()
    }

    fn iter(&self) -> impl Iterator<Item = &str> + '_ {
        let starts = std::iter::once(0).chain(self.ends.iter().copied());
        starts.zip(self.ends).map(|(a, &b)| &self.text[a..b])
    }
}

impl<'p, 't> Records<'p, 't> {
    fn new(parser: &'p mut csv_core::Reader, text: &'t str) -> Self {
        Records {
            parser,
            input: text.as_bytes(),
            bytes: vec![0; 1024],
            ends: vec![0; 16],
        }
    }

    /// The next record and its line: the line the parser had reached when it started on
    /// the record (a record after comment lines is counted from the first of them).
    fn next(&mut self, file: &str) -> Result<Option<(usize, Fields<'_>)>, InputError> {
        use csv_core::ReadRecordResult::*;
        let line = self.parser.line() as usize;
        let (mut n_bytes, mut n_ends) = (0, 0);
        loop {
            let (result, n_in, n_out, n_end) = self.parser.read_record(
                self.input,
                &mut self.bytes[n_bytes..],
                &mut self.ends[n_ends..],
            );
            self.input = &self.input[n_in..];
            n_bytes += n_out;
            n_ends += n_end;
            match result {
                // An empty input is the end: the parser finishes the last record then.
                InputEmpty => {}
                OutputFull => self.bytes.resize(self.bytes.len() * 2, 0),
                OutputEndsFull => self.ends.resize(self.ends.len() * 2, 0),
                Record => break,
                End => return Ok(None),
            }
        }
        // The input was UTF-8 and the parser removes only ASCII (quotes, separators).
        let text = std::str::from_utf8(&self.bytes[..n_bytes]).map_err(|e| {
            InputError::new(file, format!("malformed CSV: invalid UTF-8 ({e})")).at_line(line)
        })?;
        Ok(Some((
            line,
            Fields {
                text,
                ends: &self.ends[..n_ends],
            },
        )))
    }
}

/// A parsed CSV table: named numeric columns.
#[derive(Debug, Clone, PartialEq)]
pub struct CsvTable {
    /// The file the table came from (for messages).
    pub file: String,
    /// Column names, as in the header (units are part of the name: `time_s`, `thrust_vac_N`).
    pub headers: Vec<String>,
    /// Columns of values, one per header.
    pub columns: Vec<Vec<f64>>,
    /// 1-based line of each data row.
    pub lines: Vec<usize>,
    /// 1-based line of the header.
    pub header_line: usize,
}

impl CsvTable {
    /// Parses CSV text. Lines starting with `#` are comments. Columns named in `text_columns`
    /// may hold text (they are kept out of `columns` and read with [`CsvTable::parse_mixed`]).
    pub fn parse(file: &str, text: &str) -> Result<CsvTable, InputError> {
        Self::parse_mixed(file, text, &[]).map(|(t, _)| t)
    }

    /// Parses CSV text where the columns named in `text_columns` are text; returns the numeric
    /// table and the text columns (in the order of `text_columns`).
    pub fn parse_mixed(
        file: &str,
        text: &str,
        text_columns: &[&str],
    ) -> Result<(CsvTable, Vec<Vec<String>>), InputError> {
        with_parser(|parser| Self::parse_records(file, text, text_columns, parser))
    }

    fn parse_records(
        file: &str,
        text: &str,
        text_columns: &[&str],
        parser: &mut csv_core::Reader,
    ) -> Result<(CsvTable, Vec<Vec<String>>), InputError> {
        let mut records = Records::new(parser, text);
        // Fields are trimmed here (`str::trim`, Unicode white space), not by the reader.
        let headers: Vec<String> = match records.next(file)? {
            Some((_, header)) => header.iter().map(|h| h.trim().to_string()).collect(),
            None => Vec::new(),
        };
        // The header is the first line that is neither a comment nor blank.
        let header_line = text
            .lines()
            .position(|l| !l.starts_with('#') && !l.trim().is_empty())
            .map_or(1, |i| i + 1);
        if headers.is_empty() || headers.iter().all(|h| h.is_empty()) {
            return Err(InputError::new(
                file,
                "empty table: a header row naming the columns is needed",
            )
            .at_line(1));
        }
        for (i, h) in headers.iter().enumerate() {
            if h.is_empty() {
                return Err(
                    InputError::new(file, format!("column {} has an empty name", i + 1))
                        .at_line(header_line),
                );
            }
            if headers[..i].contains(h) {
                return Err(InputError::new(file, "the column name appears twice")
                    .at_line(header_line)
                    .with_key(h.clone()));
            }
        }
        let is_text: Vec<bool> = headers
            .iter()
            .map(|h| text_columns.contains(&h.as_str()))
            .collect();
        let mut columns: Vec<Vec<f64>> = vec![Vec::new(); headers.len()];
        let mut texts: Vec<Vec<String>> = vec![Vec::new(); text_columns.len()];
        let mut lines = Vec::new();
        while let Some((line, record)) = records.next(file)? {
            if record.len() != headers.len() {
                return Err(InputError::new(
                    file,
                    format!(
                        "row has {} values, the header names {} columns ({})",
                        record.len(),
                        headers.len(),
                        headers.join(",")
                    ),
                )
                .at_line(line));
            }
            for (i, field) in record.iter().map(str::trim).enumerate() {
                if is_text[i] {
                    let k = text_columns
                        .iter()
                        .position(|c| *c == headers[i])
                        .unwrap_or(0);
                    texts[k].push(field.to_string());
                    continue;
                }
                let value: f64 = field.parse().map_err(|_| {
                    InputError::new(file, format!("`{field}` is not a number"))
                        .at_line(line)
                        .with_key(headers[i].clone())
                })?;
                if !value.is_finite() {
                    return Err(InputError::new(
                        file,
                        format!(
                            "`{field}` is not a finite number (NaN and infinities are not allowed)"
                        ),
                    )
                    .at_line(line)
                    .with_key(headers[i].clone()));
                }
                columns[i].push(value);
            }
            lines.push(line);
        }
        if lines.is_empty() {
            return Err(
                InputError::new(file, "the table has a header but no data rows")
                    .at_line(header_line),
            );
        }
        for c in text_columns {
            if !headers.iter().any(|h| h == c) {
                return Err(missing_column(file, header_line, c, &headers));
            }
        }
        let numeric: Vec<usize> = (0..headers.len()).filter(|&i| !is_text[i]).collect();
        let table = CsvTable {
            file: file.to_string(),
            headers: numeric.iter().map(|&i| headers[i].clone()).collect(),
            columns: numeric
                .iter()
                .map(|&i| std::mem::take(&mut columns[i]))
                .collect(),
            lines,
            header_line,
        };
        Ok((table, texts))
    }

    /// The values of a column, or an error naming the columns that exist.
    pub fn column(&self, name: &str) -> Result<&[f64], InputError> {
        self.headers
            .iter()
            .position(|h| h == name)
            .map(|i| self.columns[i].as_slice())
            .ok_or_else(|| missing_column(&self.file, self.header_line, name, &self.headers))
    }

    /// Whether a column exists.
    pub fn has_column(&self, name: &str) -> bool {
        self.headers.iter().any(|h| h == name)
    }

    /// A 1-D table of `y_col` against `x_col` (the axis must increase strictly).
    pub fn table1(&self, x_col: &str, y_col: &str, outside: Outside) -> Result<Table1, InputError> {
        let x = self.column(x_col)?;
        let y = self.column(y_col)?;
        check_axis(&self.file, x_col, x, &self.lines)?;
        Ok(Table1 {
            name: format!("{}:{}", self.file, y_col),
            x: x.to_vec(),
            y: y.to_vec(),
            outside,
            hint: Bracket::default(),
            kinks: Kinks::default(),
        })
    }
}

fn missing_column(file: &str, line: usize, name: &str, headers: &[String]) -> InputError {
    InputError::new(
        file,
        format!(
            "missing column `{name}` (the header has: {})",
            headers.join(", ")
        ),
    )
    .at_line(line)
    .with_key(name.to_string())
}

fn check_axis(file: &str, col: &str, x: &[f64], lines: &[usize]) -> Result<(), InputError> {
    for i in 1..x.len() {
        if x[i] <= x[i - 1] {
            return Err(InputError::new(
                file,
                format!(
                    "the axis must increase strictly: {} follows {} (line {})",
                    x[i],
                    x[i - 1],
                    lines.get(i - 1).copied().unwrap_or(0)
                ),
            )
            .at_line(lines.get(i).copied().unwrap_or(0))
            .with_key(col.to_string()));
        }
    }
    Ok(())
}

/// What a table does outside its axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Outside {
    /// Hold the end values.
    Clamp,
    /// Refuse: evaluation outside the axis is an error.
    Error,
}

/// Evaluation outside a table that does not extrapolate.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{table}: {x} is outside the table's axis [{lo}, {hi}]")]
pub struct OutOfRange {
    /// The table.
    pub table: String,
    /// The argument.
    pub x: f64,
    /// Axis start.
    pub lo: f64,
    /// Axis end.
    pub hi: f64,
}

/// A 1-D table with linear interpolation.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Table1 {
    /// Name for messages (`file:column`).
    pub name: String,
    x: Vec<f64>,
    y: Vec<f64>,
    outside: Outside,
    /// The interval of the last lookup: a flight asks for nearby abscissae in turn.
    #[serde(skip)]
    hint: Bracket,
    /// The nodes where the slope changes ([`Table1::node_after`]), found when first asked.
    #[serde(skip)]
    kinks: Kinks,
}

/// The kinks of a table, a function of its nodes found once.
#[derive(Debug, Default, Clone)]
struct Kinks(std::sync::OnceLock<Vec<f64>>);

/// Like the search hint, a cache that holds no part of the table's value.
impl PartialEq for Kinks {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// The index `i` of the last interval [x[i−1], x[i]) found, where the next search starts. An
/// atomic (relaxed) rather than a `Cell`, so that a vehicle can be shared between threads; the
/// interval found does not depend on it, only the time it takes.
#[derive(Debug, Default)]
struct Bracket(std::sync::atomic::AtomicUsize);

impl Bracket {
    fn get(&self) -> usize {
        self.0.load(std::sync::atomic::Ordering::Relaxed)
    }

    fn set(&self, i: usize) {
        self.0.store(i, std::sync::atomic::Ordering::Relaxed);
    }
}

impl Clone for Bracket {
    fn clone(&self) -> Self {
        Bracket(std::sync::atomic::AtomicUsize::new(self.get()))
    }
}

/// A search hint holds no part of the table's value.
impl PartialEq for Bracket {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl Table1 {
    /// Builds a table from an axis and values; the axis must increase strictly and both must be
    /// finite and of equal, non-zero length.
    pub fn new(
        name: impl Into<String>,
        x: Vec<f64>,
        y: Vec<f64>,
        outside: Outside,
    ) -> Result<Self, InputError> {
        let name = name.into();
        if x.is_empty() || x.len() != y.len() {
            return Err(InputError::new(
                name,
                format!(
                    "a table needs as many values as axis points, at least one (got {} and {})",
                    x.len(),
                    y.len()
                ),
            ));
        }
        if x.iter().chain(y.iter()).any(|v| !v.is_finite()) {
            return Err(InputError::new(name, "NaN or infinite value in a table"));
        }
        let lines: Vec<usize> = (1..=x.len()).collect();
        check_axis(&name, "axis", &x, &lines)?;
        Ok(Self {
            name,
            x,
            y,
            outside,
            hint: Bracket::default(),
            kinks: Kinks::default(),
        })
    }

    /// What it gives outside its axis.
    pub fn outside(&self) -> Outside {
        self.outside
    }

    /// A constant.
    pub fn constant(name: impl Into<String>, value: f64) -> Self {
        Self {
            name: name.into(),
            x: vec![0.0],
            y: vec![value],
            outside: Outside::Clamp,
            hint: Bracket::default(),
            kinks: Kinks::default(),
        }
    }

    /// The axis.
    pub fn axis(&self) -> &[f64] {
        &self.x
    }

    /// The values.
    pub fn values(&self) -> &[f64] {
        &self.y
    }

    /// First and last axis point.
    pub fn range(&self) -> (f64, f64) {
        (self.x[0], self.x[self.x.len() - 1])
    }

    /// Interpolated value; outside the axis it holds the end values or errs, as declared.
    pub fn eval(&self, x: f64) -> Result<f64, OutOfRange> {
        let (lo, hi) = self.range();
        if !(lo..=hi).contains(&x) && self.outside == Outside::Error {
            return Err(OutOfRange {
                table: self.name.clone(),
                x,
                lo,
                hi,
            });
        }
        Ok(self.eval_clamped(x))
    }

    /// Interpolated value, holding the end values outside the axis (NaN gives NaN).
    pub fn eval_clamped(&self, x: f64) -> f64 {
        let n = self.x.len();
        if x.is_nan() {
            return f64::NAN;
        }
        if n == 1 || x <= self.x[0] {
            return self.y[0];
        }
        if x >= self.x[n - 1] {
            return self.y[n - 1];
        }
        // The interval [i-1, i] with x[i-1] <= x < x[i] (the axis increases strictly, so it is
        // unique): the last one or its successor, else partition_point's first node strictly
        // beyond x.
        let h = self.hint.get();
        let within = |i: usize| i >= 1 && i < n && self.x[i - 1] <= x && x < self.x[i];
        let i = if within(h) {
            h
        } else if within(h + 1) {
            h + 1
        } else {
            self.x.partition_point(|&xi| xi <= x)
        };
        if i != h {
            self.hint.set(i);
        }
        let (x0, x1) = (self.x[i - 1], self.x[i]);
        let s = (x - x0) / (x1 - x0);
        self.y[i - 1] + s * (self.y[i] - self.y[i - 1])
    }

    /// The first axis node more than `margin` beyond `x` at which the interpolant changes
    /// slope (by more than a millionth of it: a node between collinear neighbours, as in a
    /// line resampled finely, is not a kink), or None past the last. The two ends are kinks
    /// (the table holds its end values outside, or refuses them).
    pub fn node_after(&self, x: f64, margin: f64) -> Option<f64> {
        let kinks = self.kinks();
        let i = kinks.partition_point(|&n| n <= x + margin);
        kinks.get(i).copied()
    }

    /// The last kink (as [`Table1::node_after`] counts them) more than `margin` below `x`, or
    /// None before the first.
    pub fn node_before(&self, x: f64, margin: f64) -> Option<f64> {
        let kinks = self.kinks();
        let i = kinks.partition_point(|&n| n < x - margin);
        i.checked_sub(1).map(|i| kinks[i])
    }

    /// The axis nodes where the slope turns, ascending, found once.
    fn kinks(&self) -> &[f64] {
        self.kinks.0.get_or_init(|| {
            let slope = |i: usize| (self.y[i + 1] - self.y[i]) / (self.x[i + 1] - self.x[i]);
            (0..self.x.len())
                .filter(|&i| {
                    if i == 0 || i + 1 == self.x.len() {
                        return true;
                    }
                    let (before, after) = (slope(i - 1), slope(i));
                    (after - before).abs() > 1e-6 * before.abs().max(after.abs())
                })
                .map(|i| self.x[i])
                .collect()
        })
    }

    /// The axis nodes strictly inside (a, b): where the interpolant has kinks.
    pub fn nodes_between(&self, a: f64, b: f64) -> impl Iterator<Item = f64> + '_ {
        self.x.iter().copied().filter(move |&x| x > a && x < b)
    }
}

/// A 2-D table on a full grid with bilinear interpolation.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Table2 {
    /// Name for messages.
    pub name: String,
    x: Vec<f64>,
    y: Vec<f64>,
    /// Values, row-major: `z[i * y.len() + j]` at (x[i], y[j]).
    z: Vec<f64>,
    outside: Outside,
}

impl Table2 {
    /// Builds a 2-D table from a CSV in long form: one row per grid point with columns
    /// `x_col`, `y_col`, `z_col`; every (x, y) of the grid must be present exactly once.
    pub fn from_long(
        table: &CsvTable,
        x_col: &str,
        y_col: &str,
        z_col: &str,
        outside: Outside,
    ) -> Result<Self, InputError> {
        let xs = table.column(x_col)?;
        let ys = table.column(y_col)?;
        let zs = table.column(z_col)?;
        let mut x: Vec<f64> = xs.to_vec();
        x.sort_by(f64::total_cmp);
        x.dedup();
        let mut y: Vec<f64> = ys.to_vec();
        y.sort_by(f64::total_cmp);
        y.dedup();
        let mut z = vec![f64::NAN; x.len() * y.len()];
        for k in 0..xs.len() {
            let i = x.partition_point(|&v| v < xs[k]);
            let j = y.partition_point(|&v| v < ys[k]);
            let cell = &mut z[i * y.len() + j];
            if !cell.is_nan() {
                return Err(InputError::new(
                    &table.file,
                    format!(
                        "the grid point ({x_col} = {}, {y_col} = {}) appears twice",
                        xs[k], ys[k]
                    ),
                )
                .at_line(table.lines[k]));
            }
            *cell = zs[k];
        }
        if let Some(missing) = z.iter().position(|v| v.is_nan()) {
            return Err(InputError::new(
                &table.file,
                format!(
                    "the grid is incomplete: no row for ({x_col} = {}, {y_col} = {}); a 2-D table needs every combination",
                    x[missing / y.len()],
                    y[missing % y.len()]
                ),
            )
            .with_key(z_col.to_string()));
        }
        Ok(Self {
            name: format!("{}:{}", table.file, z_col),
            x,
            y,
            z,
            outside,
        })
    }

    /// Interpolated value at (x, y); outside the grid it holds the edges or errs, as declared.
    /// A NaN argument gives NaN when the table holds its edges (as [`Table1::eval_clamped`]
    /// does), and an error when it refuses values outside its axes.
    pub fn eval(&self, x: f64, y: f64) -> Result<f64, OutOfRange> {
        if self.outside == Outside::Error {
            for (v, axis) in [(x, &self.x), (y, &self.y)] {
                let (lo, hi) = (axis[0], axis[axis.len() - 1]);
                if !(lo..=hi).contains(&v) {
                    return Err(OutOfRange {
                        table: self.name.clone(),
                        x: v,
                        lo,
                        hi,
                    });
                }
            }
        }
        if x.is_nan() || y.is_nan() {
            return Ok(f64::NAN);
        }
        let (i, s) = bracket(&self.x, x);
        let (j, t) = bracket(&self.y, y);
        let ny = self.y.len();
        let i1 = (i + 1).min(self.x.len() - 1);
        let j1 = (j + 1).min(ny - 1);
        let z00 = self.z[i * ny + j];
        let z01 = self.z[i * ny + j1];
        let z10 = self.z[i1 * ny + j];
        let z11 = self.z[i1 * ny + j1];
        Ok((1.0 - s) * ((1.0 - t) * z00 + t * z01) + s * ((1.0 - t) * z10 + t * z11))
    }

    /// The first node of the first axis more than `margin` beyond `x` (above it when `rising`,
    /// below it otherwise), or None past the axis's end: where the interpolant along x may
    /// change slope, at any y.
    pub fn x_node_toward(&self, x: f64, rising: bool, margin: f64) -> Option<f64> {
        if rising {
            let i = self.x.partition_point(|&n| n <= x + margin);
            self.x.get(i).copied()
        } else {
            let i = self.x.partition_point(|&n| n < x - margin);
            i.checked_sub(1).map(|i| self.x[i])
        }
    }
}

/// Index of the interval holding v (clamped) and the fraction within it; `v` is not NaN.
fn bracket(axis: &[f64], v: f64) -> (usize, f64) {
    let n = axis.len();
    if n == 1 || v <= axis[0] {
        return (0, 0.0);
    }
    if v >= axis[n - 1] {
        return (n - 2, 1.0);
    }
    let i = axis.partition_point(|&a| a <= v) - 1;
    (i, (v - axis[i]) / (axis[i + 1] - axis[i]))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Kinks at 0, 2, 3 and 4; 1 lies between collinear neighbours, 3 turns the slope by a
    /// two-thousandth.
    fn kinked_line() -> Table1 {
        Table1::new(
            "line",
            vec![0.0, 1.0, 2.0, 3.0, 4.0],
            vec![0.0, 2.0, 4.0, 6.0 + 1e-3, 8.0 + 1e-3],
            Outside::Clamp,
        )
        .unwrap()
    }

    #[test]
    fn the_node_after_a_point_is_the_first_beyond_its_margin() {
        let t = Table1::new(
            "t",
            vec![0.0, 1.0, 3.0],
            vec![1.0, 3.0, 4.0],
            Outside::Clamp,
        )
        .unwrap();
        assert_eq!(t.node_after(-5.0, 0.0), Some(0.0));
        assert_eq!(t.node_after(0.0, 0.0), Some(1.0));
        assert_eq!(t.node_after(0.5, 0.0), Some(1.0));
        // A node within the margin counts as passed: a sub-step ended on it takes the next.
        assert_eq!(t.node_after(1.0 - 1e-12, 1e-9), Some(3.0));
        assert_eq!(t.node_after(1.0 - 1e-6, 1e-9), Some(1.0));
        assert_eq!(t.node_after(3.0, 0.0), None);
        // A node between collinear neighbours is no kink; one where the slope turns is,
        // however slightly beyond a millionth.
        let line = kinked_line();
        assert_eq!(line.node_after(0.0, 1e-9), Some(2.0));
        assert_eq!(line.node_after(2.0, 1e-9), Some(3.0));
        assert_eq!(line.node_after(3.0, 1e-9), Some(4.0));
        let flat = Table1::new("flat", vec![0.0, 1.0, 2.0], vec![5.0; 3], Outside::Clamp).unwrap();
        assert_eq!(flat.node_after(0.5, 1e-9), Some(2.0));
    }

    #[test]
    fn the_node_before_a_point_is_the_last_kink_below_its_margin() {
        // The same kinks as `node_after` finds, searched downwards (a Mach number falling).
        let line = kinked_line();
        assert_eq!(line.node_before(9.0, 0.0), Some(4.0));
        assert_eq!(line.node_before(4.0, 0.0), Some(3.0));
        // 1 lies between collinear neighbours: no kink.
        assert_eq!(line.node_before(2.0, 1e-9), Some(0.0));
        assert_eq!(line.node_before(3.0 + 1e-12, 1e-9), Some(2.0));
        assert_eq!(line.node_before(3.0 + 1e-6, 1e-9), Some(3.0));
        assert_eq!(line.node_before(0.0, 0.0), None);
    }

    #[test]
    fn a_2d_tables_first_axis_node_toward_a_side_is_the_next_beyond_its_margin() {
        let csv = CsvTable::parse(
            "c.csv",
            "m,a,c\n0,0,1\n0,1,2\n0.8,0,3\n0.8,1,4\n2,0,5\n2,1,6\n",
        )
        .unwrap();
        let t = Table2::from_long(&csv, "m", "a", "c", Outside::Clamp).unwrap();
        assert_eq!(t.x_node_toward(0.5, true, 0.0), Some(0.8));
        assert_eq!(t.x_node_toward(0.8, true, 0.0), Some(2.0));
        assert_eq!(t.x_node_toward(0.8 - 1e-12, true, 1e-9), Some(2.0));
        assert_eq!(t.x_node_toward(2.0, true, 0.0), None);
        assert_eq!(t.x_node_toward(0.5, false, 0.0), Some(0.0));
        assert_eq!(t.x_node_toward(0.8 + 1e-12, false, 1e-9), Some(0.0));
        assert_eq!(t.x_node_toward(0.0, false, 0.0), None);
    }

    #[test]
    fn linear_interpolation_is_exact_on_a_line_and_holds_outside() {
        let t = Table1::new(
            "t",
            vec![0.0, 1.0, 3.0],
            vec![1.0, 3.0, 7.0],
            Outside::Clamp,
        )
        .unwrap();
        // y = 1 + 2x on the whole axis: interpolation reproduces a line exactly.
        for x in [0.0, 0.25, 1.0, 2.0, 2.999] {
            assert!((t.eval(x).unwrap() - (1.0 + 2.0 * x)).abs() < 1e-12);
        }
        assert_eq!(t.eval(-5.0).unwrap(), 1.0);
        assert_eq!(t.eval(10.0).unwrap(), 7.0);
    }

    #[test]
    fn strict_tables_refuse_outside_their_axis() {
        let t = Table1::new("t", vec![0.0, 1.0], vec![0.0, 1.0], Outside::Error).unwrap();
        let e = t.eval(1.5).unwrap_err();
        assert_eq!((e.lo, e.hi, e.x), (0.0, 1.0, 1.5));
        assert!(t.eval(1.0).is_ok());
    }

    #[test]
    fn csv_errors_name_file_line_and_column() {
        let e = CsvTable::parse("a.csv", "t_s,v_m\n0,1\n1,nan\n").unwrap_err();
        assert_eq!(
            (e.file.as_str(), e.line, e.key.as_deref()),
            ("a.csv", Some(3), Some("v_m"))
        );
        let e = CsvTable::parse("a.csv", "t_s,v_m\n0,1\n1\n").unwrap_err();
        assert_eq!(e.line, Some(3));
        assert!(e.message.contains("1 values"), "{e}");
        let e = CsvTable::parse("a.csv", "t_s,v_m\n0,1\n1,abc\n").unwrap_err();
        assert_eq!((e.line, e.key.as_deref()), (Some(3), Some("v_m")));
        let t = CsvTable::parse("a.csv", "# comment\nt_s,v_m\n0,1\n0,2\n").unwrap();
        let e = t.table1("t_s", "v_m", Outside::Clamp).unwrap_err();
        assert_eq!((e.line, e.key.as_deref()), (Some(4), Some("t_s")));
        let e = t.column("w_m").unwrap_err();
        assert!(e.message.contains("t_s, v_m"), "{e}");
        let e = CsvTable::parse("a.csv", "t_s,v_m\n").unwrap_err();
        assert!(e.message.contains("no data rows"));
        // The header's own line, after comments.
        let t = CsvTable::parse("a.csv", "# one\n# two\nt_s,v_m\n0,1\n").unwrap();
        assert_eq!(t.header_line, 3);
        assert_eq!(t.column("w").unwrap_err().line, Some(3));
        assert_eq!(
            CsvTable::parse("a.csv", "# c\nt_s\n").unwrap_err().line,
            Some(2)
        );
    }

    #[test]
    fn bilinear_interpolation_reproduces_a_bilinear_function() {
        let mut text = String::from("m,a_deg,c\n");
        let f = |m: f64, a: f64| 1.0 + 2.0 * m - 0.5 * a + 0.25 * m * a;
        for m in [0.0, 1.0, 2.5] {
            for a in [-4.0, 0.0, 4.0, 8.0] {
                text.push_str(&format!("{m},{a},{}\n", f(m, a)));
            }
        }
        let csv = CsvTable::parse("c.csv", &text).unwrap();
        let t = Table2::from_long(&csv, "m", "a_deg", "c", Outside::Clamp).unwrap();
        for (m, a) in [(0.3, -1.0), (1.7, 6.5), (2.5, 8.0), (0.0, -4.0)] {
            assert!((t.eval(m, a).unwrap() - f(m, a)).abs() < 1e-12);
        }
        // Held at the edges.
        assert!((t.eval(5.0, 0.0).unwrap() - f(2.5, 0.0)).abs() < 1e-12);
    }

    #[test]
    fn nan_into_a_2d_table_gives_nan_or_an_error_not_a_panic() {
        // Found by the csv_table fuzz target: a NaN argument to a clamping 2-D table fell
        // through every comparison of `bracket`, whose partition point 0 then underflowed
        // (`index out of bounds: the len is 2 but the index is 18446744073709551615`).
        let csv = CsvTable::parse("c.csv", "m,a,c\n0,0,1\n0,1,2\n1,0,3\n1,1,4\n").unwrap();
        let t = Table2::from_long(&csv, "m", "a", "c", Outside::Clamp).unwrap();
        assert!(t.eval(f64::NAN, 0.5).unwrap().is_nan());
        assert!(t.eval(0.5, f64::NAN).unwrap().is_nan());
        assert!(t.eval(f64::NAN, f64::NAN).unwrap().is_nan());
        assert_eq!(t.eval(0.5, 0.5).unwrap(), 2.5);
        let t = Table2::from_long(&csv, "m", "a", "c", Outside::Error).unwrap();
        assert!(t.eval(f64::NAN, 0.5).is_err());
        assert!(t.eval(0.5, f64::NAN).is_err());
    }

    #[test]
    fn incomplete_grid_is_refused() {
        let csv = CsvTable::parse("c.csv", "m,a,c\n0,0,1\n0,1,1\n1,0,1\n").unwrap();
        let e = Table2::from_long(&csv, "m", "a", "c", Outside::Clamp).unwrap_err();
        assert!(e.message.contains("incomplete"), "{e}");
    }

    #[test]
    fn the_kept_bracket_finds_the_interval_a_fresh_search_finds() {
        // Lookups forward, backward, on nodes, by jumps and outside the axis, each against the
        // same table never searched before (its hint at the start): the kept interval may only
        // change the time a lookup takes, never its value.
        let x: Vec<f64> = (0..40).map(|i| (i as f64).powf(1.3)).collect();
        let y: Vec<f64> = x.iter().map(|v| (v * 0.37).sin()).collect();
        let t = Table1::new("t", x.clone(), y, Outside::Clamp).unwrap();
        let mut probes: Vec<f64> = (0..400).map(|k| k as f64 * 0.31 - 3.0).collect();
        probes.extend(x.iter().copied());
        probes.extend((0..400).rev().map(|k| k as f64 * 0.29 - 2.0));
        probes.extend([120.0, 0.5, 100.0, 1.0, 60.0, 60.0, 61.0, -1.0, 1e9]);
        for p in probes {
            let fresh = t.clone();
            fresh.hint.set(0);
            assert_eq!(
                t.eval_clamped(p).to_bits(),
                fresh.eval_clamped(p).to_bits(),
                "x = {p}"
            );
        }
    }
}
