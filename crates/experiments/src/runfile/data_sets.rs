//! A run file's own observed `data_sets`: each CSV read relative to the run file's folder and
//! checked (name, columns, every cell), so that a sweep or a calibration compares with a lab's
//! data without a rebuild.

use super::schema::RunFile;
use crate::error::GaitError;
use crate::observed::{self, DataSet};

/// The shipped data sets followed by `run`'s own, in file order. Errors name the field
/// (`data_sets[1].csv`), the file, and the line and column of a bad cell.
pub fn read(run: &RunFile) -> Result<Vec<DataSet>, GaitError> {
    let mut sets = observed::data_sets();
    for (i, spec) in run.data_sets.iter().enumerate() {
        let field = |f: &str| format!("data_sets[{i}].{f}");
        let name = &spec.name;
        if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c)) {
            return Err(GaitError::field(
                field("name"),
                format!("`{name}`: use letters, digits and - _ . only"),
            ));
        }
        if sets.iter().any(|d| &d.name == name) {
            return Err(GaitError::field(
                field("name"),
                format!("`{name}` is already a data set's name (the shipped ones are wbds_young_treadmill and winter_table_a1)"),
            ));
        }
        let path = run.linked_path(&spec.csv);
        let text = crate::input::read_text(&path, crate::input::MAX_INPUT_BYTES)
            .map_err(|e| GaitError::field(field("csv"), format!("cannot read {e}")))?;
        let observations = observed::parse_csv(&text)
            .map_err(|e| GaitError::field(field("csv"), format!("{}: {e}", path.display())))?;
        sets.push(DataSet {
            name: name.clone(),
            label: spec.label.clone().unwrap_or_else(|| crate::label::default_label(name)),
            citation: spec.citation.clone().unwrap_or_else(|| spec.csv.clone()),
            observations,
            csv: Some(spec.csv.clone()),
        });
    }
    Ok(sets)
}
