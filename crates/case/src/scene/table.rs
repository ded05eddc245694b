//! Motion tables: the CSV file `[motion.table]` names, read into columns.

use super::error::read_text;
use super::{MotionTable, SceneError};
use std::path::Path;

/// A motion table read from CSV: one entry per row, SI units except angles.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TableData {
    /// Time (s), strictly increasing.
    pub t: Vec<f64>,
    /// Rotation about x (degrees).
    pub roll_deg: Vec<f64>,
    /// Rotation about y (degrees).
    pub pitch_deg: Vec<f64>,
    /// Rotation about z (degrees).
    pub yaw_deg: Vec<f64>,
    /// Displacement along world x (m).
    pub x: Vec<f64>,
    /// Displacement along world y (m).
    pub y: Vec<f64>,
    /// Displacement along world z (m).
    pub z: Vec<f64>,
}

/// Column names of a motion table, in [`TableData`] order.
pub const TABLE_COLUMNS: [&str; 7] = ["t", "roll_deg", "pitch_deg", "yaw_deg", "x", "y", "z"];

impl TableData {
    /// Number of rows.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether the table has no rows (never true for a loaded table).
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    fn column_mut(&mut self, k: usize) -> &mut Vec<f64> {
        match k {
            0 => &mut self.t,
            1 => &mut self.roll_deg,
            2 => &mut self.pitch_deg,
            3 => &mut self.yaw_deg,
            4 => &mut self.x,
            5 => &mut self.y,
            _ => &mut self.z,
        }
    }

    /// Append one row, its cells in the header's order `map`.
    fn push_row(&mut self, map: &[usize; 7], cells: &[&str]) -> Result<(), String> {
        if cells.len() != 7 {
            return Err(format!(
                "expected 7 comma-separated values, found {}",
                cells.len()
            ));
        }
        for (k, &c) in map.iter().enumerate() {
            let v: f64 = cells[c].parse().map_err(|_| {
                format!(
                    "column {}: {:?} is not a number",
                    TABLE_COLUMNS[k], cells[c]
                )
            })?;
            if !v.is_finite() {
                return Err(format!("column {}: {v} is not finite", TABLE_COLUMNS[k]));
            }
            self.column_mut(k).push(v);
        }
        let n = self.t.len();
        if n >= 2 && self.t[n - 1] <= self.t[n - 2] {
            return Err(format!(
                "times must increase strictly ({} after {})",
                self.t[n - 1],
                self.t[n - 2]
            ));
        }
        Ok(())
    }
}

impl MotionTable {
    /// Read a motion table (CSV). The first non-blank, non-`#` line is the
    /// header naming the seven columns of [`TABLE_COLUMNS`] in any order;
    /// every further line holds seven finite numbers; at least two rows;
    /// times strictly increasing. Blank lines and lines starting with `#`
    /// are skipped.
    pub fn load(path: &Path) -> Result<TableData, SceneError> {
        let text = read_text(path)?;
        parse_table(&text, path)
    }

    /// [`MotionTable::load`] of this table's `path`.
    pub fn read(&self) -> Result<TableData, SceneError> {
        MotionTable::load(&self.path)
    }
}

fn parse_table(text: &str, path: &Path) -> Result<TableData, SceneError> {
    let err = |line: usize, message: String| SceneError::Table {
        path: path.to_path_buf(),
        line,
        message,
    };
    let mut order: Option<[usize; 7]> = None;
    let mut data = TableData::default();
    for (i, raw) in text.lines().enumerate() {
        let line_no = i + 1;
        let line = raw.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        match order {
            None => order = Some(header_order(&cells).map_err(|m| err(line_no, m))?),
            Some(map) => data.push_row(&map, &cells).map_err(|m| err(line_no, m))?,
        }
    }
    if order.is_none() {
        return Err(err(
            0,
            format!("empty table: expected a header {}", TABLE_COLUMNS.join(",")),
        ));
    }
    if data.len() < 2 {
        return Err(err(
            0,
            format!("needs at least 2 rows, found {}", data.len()),
        ));
    }
    Ok(data)
}

/// For each column of [`TABLE_COLUMNS`], its place among the header's cells.
fn header_order(cells: &[&str]) -> Result<[usize; 7], String> {
    let mut map = [usize::MAX; 7];
    for (c, name) in cells.iter().enumerate() {
        let Some(k) = TABLE_COLUMNS.iter().position(|n| n == name) else {
            return Err(format!(
                "unknown column {name:?} in the header, expected {}",
                TABLE_COLUMNS.join(", ")
            ));
        };
        if map[k] != usize::MAX {
            return Err(format!("column {name:?} appears twice"));
        }
        map[k] = c;
    }
    if let Some(k) = map.iter().position(|&c| c == usize::MAX) {
        return Err(format!(
            "the header lacks column {:?} (expected {})",
            TABLE_COLUMNS[k],
            TABLE_COLUMNS.join(", ")
        ));
    }
    Ok(map)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table_err(text: &str) -> (usize, String) {
        match parse_table(text, Path::new("m.csv")) {
            Err(SceneError::Table { line, message, .. }) => (line, message),
            other => panic!("expected a table error, got {other:?}"),
        }
    }

    #[test]
    fn motion_table_parses_and_reorders_columns() {
        let text = "# header follows\nt, x, y, z, roll_deg, pitch_deg, yaw_deg\n0, 0, 0, 0, 0, 0, 0\n\n0.5, 0.1, 0.2, 0.3, 1, 2, 3\n";
        let d = parse_table(text, Path::new("m.csv")).unwrap();
        assert_eq!(d.t, vec![0.0, 0.5]);
        assert_eq!(d.x, vec![0.0, 0.1]);
        assert_eq!(d.z, vec![0.0, 0.3]);
        assert_eq!(d.roll_deg, vec![0.0, 1.0]);
        assert_eq!(d.yaw_deg, vec![0.0, 3.0]);
    }

    #[test]
    fn motion_table_errors_carry_line_numbers() {
        let h = "t,roll_deg,pitch_deg,yaw_deg,x,y,z\n";
        assert_eq!(table_err("0,0,0,0,0,0,0\n1,0,0,0,0,0,0\n").0, 1);
        let (line, m) = table_err("t,roll,pitch_deg,yaw_deg,x,y,z\n");
        assert_eq!(line, 1);
        assert!(m.contains("\"roll\""), "{m}");
        let (line, m) = table_err("t,roll_deg,pitch_deg,yaw_deg,x,y\n");
        assert_eq!(line, 1);
        assert!(m.contains("\"z\""), "{m}");
        let (line, m) = table_err(&format!("{h}0,0,0,0,0,0,0\n1,0,0,0,0,0\n"));
        assert_eq!(line, 3);
        assert!(m.contains("found 6"), "{m}");
        let (line, m) = table_err(&format!("{h}0,0,0,0,0,0,0\n1,0,0,abc,0,0,0\n"));
        assert_eq!(line, 3);
        assert!(m.contains("yaw_deg"), "{m}");
        let (line, m) = table_err(&format!("{h}0,0,0,0,0,0,0\n\n0,0,0,0,0,0,0\n"));
        assert_eq!(line, 4);
        assert!(m.contains("increase"), "{m}");
        let (line, _) = table_err(&format!("{h}0,0,0,0,0,0,0\n1,0,0,0,0,NaN,0\n"));
        assert_eq!(line, 3);
        assert_eq!(table_err(&format!("{h}0,0,0,0,0,0,0\n")).0, 0);
        assert_eq!(table_err("# nothing\n").0, 0);
    }
}
