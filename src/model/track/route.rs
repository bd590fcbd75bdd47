//! The track along the route (model.md 2e, parameter `track.route`): support data that change
//! sleeper by sleeper, read from a CSV file.
//!
//! File format: a header line naming the columns, `x` [m] and any of the [`Field`]s' columns, then
//! one row a line, its cells separated by commas, semicolons or tabs (an empty cell is allowed and
//! means "no change here" for that field); '#' starts a comment, blank lines are skipped; UTF-8,
//! with or without a byte-order mark. x increases strictly. Only a regular file of at most
//! [`MAX_FILE_BYTES`] with at most [`MAX_ROWS`] rows is read, once, the way `rail.profile` is: its
//! rows then travel with the FMU state ([`RouteTable`]), so a restore reads no file.
//!
//! Each field reads "from here on": a sleeper at x_i (support 1: an element, at its midpoint)
//! takes, for each field, the value of the last row with x <= x_i whose cell for that field is not
//! empty; where there is none, the parameter's value ([`Route::sleeper`], [`Route::foundation`]).
//! A value equal to the parameter's is the same double, so a route whose every row equals the
//! parameters assembles the same matrices bit for bit.

use super::supports::{SleeperConfig, Support};
use super::TrackConfig;
use crate::model::data_file;
use crate::model::serde_bits;
use crate::model::validation::{in_range, number, ConfigError};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::sync::Arc;

/// Most rows a route may have (2^20: a sleeper-by-sleeper survey of 655 km at 0.625 m).
pub const MAX_ROWS: usize = 1 << 20;
/// Largest file read, bytes: 64 MiB, room for 2^20 rows of a few columns.
pub const MAX_FILE_BYTES: u64 = 64 << 20;
/// Largest |x| accepted, m: beyond `train.x0`'s range of 1e8 m, where a double still resolves
/// 0.1 µm.
pub const MAX_ABS_X: f64 = 1e9;
/// Largest gap accepted, m: 0.1 m, far beyond any deflection of a loaded track (a larger value
/// is almost surely a file written in millimetres).
pub const MAX_GAP: f64 = 0.1;

/// A column of a route file besides `x`: one of the track's support data.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Field {
    PadK,
    PadC,
    SleeperM,
    SubstructureK,
    SubstructureC,
    BallastK,
    BallastC,
    BallastM,
    SubgradeK,
    SubgradeC,
    /// The void under a sleeper, m (supports 2 and 3).
    Gap,
    /// The continuous foundation per metre (support 1).
    K,
    C,
}

impl Field {
    pub const ALL: [Field; 13] = [
        Self::PadK,
        Self::PadC,
        Self::SleeperM,
        Self::SubstructureK,
        Self::SubstructureC,
        Self::BallastK,
        Self::BallastC,
        Self::BallastM,
        Self::SubgradeK,
        Self::SubgradeC,
        Self::Gap,
        Self::K,
        Self::C,
    ];

    /// The column's name in a route file.
    pub fn column(self) -> &'static str {
        match self {
            Self::PadK => "pad.k",
            Self::PadC => "pad.c",
            Self::SleeperM => "sleeper.m",
            Self::SubstructureK => "substructure.k",
            Self::SubstructureC => "substructure.c",
            Self::BallastK => "ballast.k",
            Self::BallastC => "ballast.c",
            Self::BallastM => "ballast.m",
            Self::SubgradeK => "subgrade.k",
            Self::SubgradeC => "subgrade.c",
            Self::Gap => "gap",
            Self::K => "k",
            Self::C => "c",
        }
    }

    /// The parameter whose unit, meaning and range the field has (None for the gap, which has no
    /// parameter: 0 everywhere without a route).
    fn parameter(self) -> Option<&'static str> {
        Some(match self {
            Self::PadK => "track.pad.k",
            Self::PadC => "track.pad.c",
            Self::SleeperM => "track.sleeper.m",
            Self::SubstructureK => "track.substructure.k",
            Self::SubstructureC => "track.substructure.c",
            Self::BallastK => "track.ballast.k",
            Self::BallastC => "track.ballast.c",
            Self::BallastM => "track.ballast.m",
            Self::SubgradeK => "track.subgrade.k",
            Self::SubgradeC => "track.subgrade.c",
            Self::K => "track.k",
            Self::C => "track.c",
            Self::Gap => return None,
        })
    }

    /// Whether the support has this datum.
    pub fn used_by(self, support: Support) -> bool {
        match self {
            Self::K | Self::C => support == Support::Continuous,
            Self::PadK | Self::PadC | Self::SleeperM | Self::Gap => support != Support::Continuous,
            Self::SubstructureK | Self::SubstructureC => support == Support::TwoLayer,
            Self::BallastK | Self::BallastC | Self::BallastM | Self::SubgradeK | Self::SubgradeC => {
                support == Support::ThreeLayer
            }
        }
    }

    fn from_column(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|f| f.column() == name)
    }

    /// A cell's value within the field's range (NaN: an empty cell), or why not.
    fn check(self, value: f64) -> Result<(), String> {
        if value.is_nan() {
            return Ok(());
        }
        match self.parameter() {
            Some(parameter) => in_range(parameter, value).map_err(|e| {
                format!(
                    "{} = {}: expected {} (the range of {parameter})",
                    self.column(),
                    e.value,
                    e.expected
                )
            }),
            None if value < 0.0 => Err(format!("a negative gap, {} m: a gap is >= 0", number(value))),
            None if value <= MAX_GAP => Ok(()),
            None => Err(format!(
                "gap = {} m: expected a gap within [0, {}] m",
                number(value),
                number(MAX_GAP)
            )),
        }
    }
}

/// The rows of a route file as read: what the FMU state carries, and all that is needed to
/// rebuild the route.
#[derive(Clone, Debug, PartialEq)]
pub struct RouteTable(Arc<TableData>);

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct TableData {
    /// The columns besides x, in the file's order.
    columns: Vec<Field>,
    #[serde(with = "serde_bits::vec")]
    x: Vec<f64>,
    /// Row by row, one cell per column; NaN for an empty cell.
    #[serde(with = "serde_bits::vec")]
    cells: Vec<f64>,
}

impl Serialize for RouteTable {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.0.serialize(s)
    }
}

impl<'de> Deserialize<'de> for RouteTable {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        TableData::deserialize(d).map(|t| Self(Arc::new(t)))
    }
}

impl RouteTable {
    /// The table of a file's contents for `support`, or why not (naming the line, the row and the
    /// column; for the parser's tests and fuzzing).
    pub fn parse(bytes: &[u8], support: Support) -> Result<Self, String> {
        parse(bytes, support).map(|t| Self(Arc::new(t)))
    }

    pub fn rows(&self) -> usize {
        self.0.x.len()
    }

    /// Bytes the table holds (8 per cell and per x).
    pub fn bytes(&self) -> usize {
        8 * (self.0.x.len() + self.0.cells.len())
    }

    /// A table from an FMU state passes the checks a file's does, rows named by number.
    fn check(&self, support: Support) -> Result<(), String> {
        let t = &*self.0;
        check_columns(&t.columns, support).map_err(|why| format!("has in its header: {why}"))?;
        let (rows, width) = (t.x.len(), t.columns.len());
        if rows == 0 || rows > MAX_ROWS || t.cells.len() != rows * width {
            return Err(format!(
                "has {rows} rows of {} cells for {width} columns: 1 to {MAX_ROWS} rows are needed",
                t.cells.len()
            ));
        }
        for (r, &x) in t.x.iter().enumerate() {
            let at = |why: String| format!("has in row {}: {why}", r + 1);
            check_x(x, (r > 0).then(|| t.x[r - 1])).map_err(at)?;
            for (&field, &value) in t.columns.iter().zip(&t.cells[r * width..(r + 1) * width]) {
                field
                    .check(value)
                    .map_err(|why| at(format!("column {}: {why}", field.column())))?;
            }
        }
        Ok(())
    }
}

/// The route as the track's assembly reads it: for each field, where its value changes.
#[derive(Clone, Debug, PartialEq)]
pub struct Route {
    table: RouteTable,
    /// Per field (in [`Field::ALL`]'s order), the (x, value) of its non-empty cells, x increasing.
    changes: Vec<Vec<(f64, f64)>>,
}

impl Route {
    /// The route of `cfg.route` for `support`: read from its file (`table` None) or taken from an
    /// FMU state (`table` Some); None without a route. The error names `track.route`, the file,
    /// and the line, row and column.
    pub fn build(path: &str, support: Support, table: Option<&RouteTable>) -> Result<Option<Self>, ConfigError> {
        if path.is_empty() {
            return match table {
                None => Ok(None),
                Some(_) => Err(bad(path, "is not named, yet the state holds a route's rows")),
            };
        }
        let table = match table {
            None => {
                let bytes = data_file::read_regular_file(path, MAX_FILE_BYTES).map_err(|why| bad(path, &why))?;
                RouteTable::parse(&bytes, support).map_err(|why| bad(path, &why))?
            }
            Some(table) => {
                table.check(support).map_err(|why| bad(path, &why))?;
                table.clone()
            }
        };
        Ok(Some(Self::from_table(table)))
    }

    /// The route of a parsed table (for the parser's fuzz target; [`Route::build`] is the way in).
    pub fn from_parsed(table: RouteTable) -> Self {
        Self::from_table(table)
    }

    fn from_table(table: RouteTable) -> Self {
        let t = &*table.0;
        let width = t.columns.len();
        let changes = Field::ALL
            .iter()
            .map(|field| match t.columns.iter().position(|c| c == field) {
                None => Vec::new(),
                Some(j) => (0..t.x.len())
                    .map(|r| (t.x[r], t.cells[r * width + j]))
                    .filter(|(_, v)| !v.is_nan())
                    .collect(),
            })
            .collect();
        Self { table, changes }
    }

    pub fn table(&self) -> &RouteTable {
        &self.table
    }

    /// The field's value at x: the last change at or before x, else `parameter`.
    pub fn value(&self, field: Field, x: f64, parameter: f64) -> f64 {
        let changes = &self.changes[field as usize];
        match changes.partition_point(|&(at, _)| at <= x) {
            0 => parameter,
            i => changes[i - 1].1,
        }
    }

    /// The data of the sleeper at x: the parameters `base` with the route's values there.
    pub fn sleeper(&self, base: &SleeperConfig, x: f64) -> SleeperConfig {
        let v = |field, parameter| self.value(field, x, parameter);
        SleeperConfig {
            pad_k: v(Field::PadK, base.pad_k),
            pad_c: v(Field::PadC, base.pad_c),
            sleeper_mass: v(Field::SleeperM, base.sleeper_mass),
            substructure_k: v(Field::SubstructureK, base.substructure_k),
            substructure_c: v(Field::SubstructureC, base.substructure_c),
            ballast_k: v(Field::BallastK, base.ballast_k),
            ballast_c: v(Field::BallastC, base.ballast_c),
            ballast_mass: v(Field::BallastM, base.ballast_mass),
            subgrade_k: v(Field::SubgradeK, base.subgrade_k),
            subgrade_c: v(Field::SubgradeC, base.subgrade_c),
            ..base.clone()
        }
    }

    /// Every field's value at x (in [`Field::ALL`]'s order), the parameters' where no row gives
    /// one: two places with equal data carry the same track.
    pub fn local(&self, cfg: &TrackConfig, x: f64) -> [f64; 13] {
        let s = &cfg.sleepers;
        let parameters = [
            s.pad_k,
            s.pad_c,
            s.sleeper_mass,
            s.substructure_k,
            s.substructure_c,
            s.ballast_k,
            s.ballast_c,
            s.ballast_mass,
            s.subgrade_k,
            s.subgrade_c,
            0.0,
            cfg.k,
            cfg.c,
        ];
        std::array::from_fn(|f| self.value(Field::ALL[f], x, parameters[f]))
    }

    /// The track's data at the softest place along the route: the parameters, or the route's
    /// values at the row whose foundation a slow load feels softest ([`TrackConfig::equivalent_k`]).
    /// The divergence bounds scale with it, so that a soft stretch the FMU accepts also runs.
    pub fn softest(&self, cfg: &TrackConfig) -> TrackConfig {
        let at = |x: f64| {
            let (k, c) = self.foundation((cfg.k, cfg.c), x);
            TrackConfig {
                k,
                c,
                sleepers: self.sleeper(&cfg.sleepers, x),
                ..cfg.clone()
            }
        };
        self.table
            .0
            .x
            .iter()
            .map(|&x| at(x))
            .fold(cfg.clone(), |softest, here| {
                if here.equivalent_k() < softest.equivalent_k() {
                    here
                } else {
                    softest
                }
            })
    }

    /// The gap under the sleeper at x, m (0 where no row gives one).
    pub fn gap(&self, x: f64) -> f64 {
        self.value(Field::Gap, x, 0.0)
    }

    /// The largest gap of any row, m.
    pub fn largest_gap(&self) -> f64 {
        self.changes[Field::Gap as usize]
            .iter()
            .fold(0.0, |m, &(_, g)| m.max(g))
    }

    /// The continuous foundation (k, c) at x, from the parameters (k, c) and the route.
    pub fn foundation(&self, (k, c): (f64, f64), x: f64) -> (f64, f64) {
        (self.value(Field::K, x, k), self.value(Field::C, x, c))
    }
}

fn bad(path: &str, why: &str) -> ConfigError {
    ConfigError {
        field: "track.route".into(),
        value: format!("\"{path}\""),
        expected: format!("a CSV file of the support along the route (model.md 2e): it {why}"),
    }
}

/// Cells of a line: separated by commas, semicolons or tabs, surrounding spaces trimmed.
fn cells(content: &str) -> impl Iterator<Item = &str> {
    content.split([',', ';', '\t']).map(str::trim)
}

fn parse(bytes: &[u8], support: Support) -> Result<TableData, String> {
    let text = data_file::text(bytes)?;
    let mut lines = text.lines().enumerate().filter_map(|(i, raw)| {
        let content = raw.split('#').next().unwrap_or("").trim();
        (!content.is_empty()).then_some((i + 1, content))
    });
    let Some((header_line, header)) = lines.next() else {
        return Err("has no header line naming its columns".into());
    };
    let (x_at, columns) =
        header_columns(header, support).map_err(|why| format!("has on line {header_line} (the header): {why}"))?;
    let mut data = TableData {
        columns,
        x: Vec::new(),
        cells: Vec::new(),
    };
    for (index, (line, content)) in lines.enumerate() {
        let row = index + 1;
        if row > MAX_ROWS {
            return Err(format!("has more than {MAX_ROWS} rows (line {line})"));
        }
        let at = |why: String| format!("has on line {line} (row {row}): {why}");
        let count = cells(content).count();
        if count != data.columns.len() + 1 {
            return Err(at(format!(
                "{count} cells where the header names {}",
                data.columns.len() + 1
            )));
        }
        for (j, cell) in cells(content).enumerate() {
            let column = match j.cmp(&x_at) {
                std::cmp::Ordering::Equal => None,
                std::cmp::Ordering::Less => Some(data.columns[j]),
                std::cmp::Ordering::Greater => Some(data.columns[j - 1]),
            };
            let name = column.map_or("x", Field::column);
            let value = match cell {
                "" if column.is_some() => f64::NAN,
                _ => cell
                    .parse::<f64>()
                    .ok()
                    .filter(|v| !v.is_nan())
                    .ok_or_else(|| at(format!("column {name}: \"{cell}\" is not a number")))?,
            };
            match column {
                None => {
                    check_x(value, data.x.last().copied()).map_err(at)?;
                    data.x.push(value);
                }
                Some(field) => {
                    field.check(value).map_err(|why| at(format!("column {name}: {why}")))?;
                    data.cells.push(value);
                }
            }
        }
    }
    if data.x.is_empty() {
        return Err("has no rows".into());
    }
    Ok(data)
}

/// The position of x among the header's columns and the other columns, or why not.
fn header_columns(header: &str, support: Support) -> Result<(usize, Vec<Field>), String> {
    let mut x_at = None;
    let mut columns = Vec::new();
    for (j, name) in cells(header).enumerate() {
        if name == "x" {
            if x_at.replace(j).is_some() {
                return Err("column x twice".into());
            }
            continue;
        }
        let field = Field::from_column(name).ok_or_else(|| {
            let known: Vec<&str> = Field::ALL.iter().map(|f| f.column()).collect();
            format!("unknown column \"{name}\" (known: x, {})", known.join(", "))
        })?;
        columns.push(field);
    }
    check_columns(&columns, support)?;
    let x_at = x_at.ok_or("no column x")?;
    Ok((x_at, columns))
}

/// Each column once, and each one the support uses.
fn check_columns(columns: &[Field], support: Support) -> Result<(), String> {
    for (j, &field) in columns.iter().enumerate() {
        if columns[..j].contains(&field) {
            return Err(format!("column {} twice", field.column()));
        }
        if !field.used_by(support) {
            return Err(format!(
                "column {}, which the {} (track.support) does not use",
                field.column(),
                support.describe()
            ));
        }
    }
    Ok(())
}

/// x finite, within +-MAX_ABS_X and greater than the previous row's.
fn check_x(x: f64, previous: Option<f64>) -> Result<(), String> {
    if x.is_nan() || x.abs() > MAX_ABS_X {
        return Err(format!(
            "column x: x = {} m beyond +-{} m",
            number(x),
            number(MAX_ABS_X)
        ));
    }
    match previous {
        Some(p) if x <= p => Err(format!(
            "column x: x = {} m not greater than the previous row's x = {} m",
            number(x),
            number(p)
        )),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn route(text: &str, support: Support) -> Result<Route, String> {
        RouteTable::parse(text.as_bytes(), support).map(Route::from_table)
    }

    #[test]
    fn each_field_reads_from_here_on_and_empty_cells_keep_the_last_value() {
        let r = route(
            "# survey\nx, pad.k, gap\n10, 1e8,\n20, , 0.002\n30, 3e8, 0\n",
            Support::TwoLayer,
        )
        .unwrap();
        let base = SleeperConfig::default();
        assert_eq!(
            r.sleeper(&base, 9.99).pad_k,
            base.pad_k,
            "before the first row: the parameter"
        );
        assert_eq!(r.sleeper(&base, 10.0).pad_k, 1e8, "a row applies at its own x");
        assert_eq!(r.sleeper(&base, 25.0).pad_k, 1e8, "an empty cell keeps the last value");
        assert_eq!(r.sleeper(&base, 30.0).pad_k, 3e8);
        assert_eq!(
            (r.gap(19.9), r.gap(20.0), r.gap(29.9), r.gap(31.0)),
            (0.0, 0.002, 0.002, 0.0)
        );
        assert_eq!(r.sleeper(&base, 25.0).pad_c, base.pad_c, "a field without a column");
        assert_eq!(r.largest_gap(), 0.002);
        assert_eq!(r.table().rows(), 3);
    }

    /// Every error of issue 24 names the row (or the header) and the column.
    #[test]
    fn bad_files_are_refused_naming_the_row_and_the_column() {
        let cases = [
            (
                "x,pad.k\n1,2e8\n1,2e8\n",
                Support::TwoLayer,
                "line 3 (row 2): column x: x = 1 m not greater",
            ),
            ("x,pad.q\n1,2\n", Support::TwoLayer, "unknown column \"pad.q\""),
            (
                "x,k\n1,2e8\n",
                Support::TwoLayer,
                "column k, which the pads and sleepers",
            ),
            ("x,ballast.k\n1,2e8\n", Support::TwoLayer, "column ballast.k, which"),
            (
                "x,gap\n1,0.001\n",
                Support::Continuous,
                "column gap, which the continuous",
            ),
            (
                "x,pad.k\n0,1e8\n5,-3\n",
                Support::ThreeLayer,
                "line 3 (row 2): column pad.k: pad.k = -3: expected",
            ),
            (
                "x,gap\n0,-0.001\n",
                Support::ThreeLayer,
                "row 1): column gap: a negative gap",
            ),
            ("x,gap\n0,0.5\n", Support::ThreeLayer, "column gap: gap = 0.5 m"),
            (
                "x,gap\n0,abc\n",
                Support::ThreeLayer,
                "column gap: \"abc\" is not a number",
            ),
            ("x,gap\n,0\n", Support::ThreeLayer, "column x: \"\" is not a number"),
            (
                "x,gap\n0,0,1\n",
                Support::ThreeLayer,
                "3 cells where the header names 2",
            ),
            ("pad.k\n1e8\n", Support::TwoLayer, "no column x"),
            ("x,k,k\n", Support::Continuous, "column k twice"),
            ("x,k\n", Support::Continuous, "has no rows"),
            ("x,k\n1e10,1e8\n", Support::Continuous, "beyond +-1000000000 m"),
        ];
        for (text, support, expected) in cases {
            let e = route(text, support).unwrap_err();
            assert!(e.contains(expected), "{text:?}: {e}");
        }
        let mut many = String::from("x\n");
        for i in 0..=MAX_ROWS {
            many.push_str(&format!("{i}\n"));
        }
        let e = route(&many, Support::Continuous).unwrap_err();
        assert!(e.contains(&format!("more than {MAX_ROWS} rows")), "{e}");
    }

    #[test]
    fn a_state_table_is_checked_as_a_file_is() {
        let table = RouteTable::parse(b"x,pad.k\n0,1e8\n", Support::TwoLayer).unwrap();
        assert!(table.check(Support::TwoLayer).is_ok());
        let e = table.check(Support::Continuous).unwrap_err();
        assert!(e.contains("column pad.k, which"), "{e}");
        let mut crafted = (*table.0).clone();
        crafted.cells[0] = -1.0;
        let e = RouteTable(Arc::new(crafted)).check(Support::TwoLayer).unwrap_err();
        assert!(e.contains("row 1: column pad.k"), "{e}");
        let json = serde_json::to_string(&table).unwrap();
        let back: RouteTable = serde_json::from_str(&json).unwrap();
        assert_eq!(back, table);
    }
}
