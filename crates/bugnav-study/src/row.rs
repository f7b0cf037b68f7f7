//! One row of results per episode, and the one column list that both the CSV and the
//! Parquet writers use.

use crate::study::NoiseLevels;

/// A typed cell of a row.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// Text.
    Str(String),
    /// Unsigned integer.
    U64(u64),
    /// Float (NaN when undefined, e.g. no A* optimum).
    F64(f64),
    /// Flag.
    Bool(bool),
}

/// The results of one episode.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Row {
    /// Study name.
    pub study: String,
    /// Experiment name.
    pub experiment: String,
    /// Episode id (canonical order in the study).
    pub episode: u64,
    /// Environment name (`generated:SEED` or a file name).
    pub environment: String,
    /// Environment index within the experiment.
    pub env_index: u64,
    /// Algorithm name.
    pub algorithm: String,
    /// Trial.
    pub trial: u64,
    /// Noise levels.
    pub noise: NoiseLevels,
    /// Seed of the controller's streams.
    pub controller_seed: u64,
    /// Seed of the noise streams.
    pub noise_seed: u64,
    /// `reached_goal` or `time_limit`.
    pub outcome: String,
    /// Reached the goal.
    pub success: bool,
    /// Why it ended.
    pub reason: String,
    /// Simulated time, s.
    pub time_s: f64,
    /// Control ticks.
    pub ticks: u64,
    /// Length of the true path, m.
    pub path_length_m: f64,
    /// The authors' trajectory length (docs/as-run.md section 5): the path plus the closest
    /// approach to the target (for a success, the path to the 1 m circle plus about 1 m).
    pub length_m: f64,
    /// A* optimum from start to target, m (NaN if none).
    pub astar_m: f64,
    /// `length_m / astar_m`.
    pub normalized_length: f64,
    /// Hit points.
    pub hits: u64,
    /// Leave points.
    pub leaves: u64,
    /// Reversals.
    pub reversals: u64,
    /// Separate contacts with walls.
    pub contacts: u64,
    /// Ticks in contact.
    pub contact_ticks: u64,
    /// True distance to the target at the end, m.
    pub final_distance_m: f64,
    /// Closest true distance to the target, m.
    pub min_distance_m: f64,
}

impl Row {
    /// The columns, in file order. Both writers use this list, so the CSV and Parquet
    /// files always have the same columns.
    pub fn columns(&self) -> Vec<(&'static str, Value)> {
        use Value::*;
        let mut c = vec![
            ("study", Str(self.study.clone())),
            ("experiment", Str(self.experiment.clone())),
            ("episode", U64(self.episode)),
            ("environment", Str(self.environment.clone())),
            ("env_index", U64(self.env_index)),
            ("algorithm", Str(self.algorithm.clone())),
            ("trial", U64(self.trial)),
        ];
        c.extend(self.noise.named().iter().map(|(k, v)| (*k, F64(*v))));
        c.extend([
            ("controller_seed", U64(self.controller_seed)),
            ("noise_seed", U64(self.noise_seed)),
            ("outcome", Str(self.outcome.clone())),
            ("success", Bool(self.success)),
            ("reason", Str(self.reason.clone())),
            ("time_s", F64(self.time_s)),
            ("ticks", U64(self.ticks)),
            ("path_length_m", F64(self.path_length_m)),
            ("length_m", F64(self.length_m)),
            ("astar_m", F64(self.astar_m)),
            ("normalized_length", F64(self.normalized_length)),
            ("hits", U64(self.hits)),
            ("leaves", U64(self.leaves)),
            ("reversals", U64(self.reversals)),
            ("contacts", U64(self.contacts)),
            ("contact_ticks", U64(self.contact_ticks)),
            ("final_distance_m", F64(self.final_distance_m)),
            ("min_distance_m", F64(self.min_distance_m)),
        ]);
        c
    }
}

/// A row that could not be read back.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct RowError(pub String);

impl Row {
    /// The inverse of [`Row::columns`]: a row from its values, in column order.
    pub fn from_values(values: Vec<Value>) -> Result<Row, RowError> {
        let n = Row::default().columns().len();
        if values.len() != n {
            return Err(RowError(format!(
                "expected {n} columns, found {}",
                values.len()
            )));
        }
        let mut it = values.into_iter();
        let mut next = || it.next().expect("length checked");
        let s = |v: Value| match v {
            Value::Str(s) => Ok(s),
            other => Err(RowError(format!("expected text, found {other:?}"))),
        };
        let u = |v: Value| match v {
            Value::U64(x) => Ok(x),
            other => Err(RowError(format!("expected an integer, found {other:?}"))),
        };
        let f = |v: Value| match v {
            Value::F64(x) => Ok(x),
            other => Err(RowError(format!("expected a number, found {other:?}"))),
        };
        let b = |v: Value| match v {
            Value::Bool(x) => Ok(x),
            other => Err(RowError(format!("expected true/false, found {other:?}"))),
        };
        let (study, experiment, episode, environment, env_index, algorithm, trial) = (
            s(next())?,
            s(next())?,
            u(next())?,
            s(next())?,
            u(next())?,
            s(next())?,
            u(next())?,
        );
        let mut levels = [0.0; 8];
        for l in levels.iter_mut() {
            *l = f(next())?;
        }
        Ok(Row {
            study,
            experiment,
            episode,
            environment,
            env_index,
            algorithm,
            trial,
            noise: NoiseLevels::from_values(levels),
            controller_seed: u(next())?,
            noise_seed: u(next())?,
            outcome: s(next())?,
            success: b(next())?,
            reason: s(next())?,
            time_s: f(next())?,
            ticks: u(next())?,
            path_length_m: f(next())?,
            length_m: f(next())?,
            astar_m: f(next())?,
            normalized_length: f(next())?,
            hits: u(next())?,
            leaves: u(next())?,
            reversals: u(next())?,
            contacts: u(next())?,
            contact_ticks: u(next())?,
            final_distance_m: f(next())?,
            min_distance_m: f(next())?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn from_values_inverts_columns() {
        let row = Row {
            study: "s".into(),
            experiment: "e".into(),
            episode: 7,
            environment: "generated:3".into(),
            env_index: 3,
            algorithm: "alg2".into(),
            trial: 1,
            noise: NoiseLevels::from_values([0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8]),
            controller_seed: 11,
            noise_seed: 12,
            outcome: "time_limit".into(),
            success: false,
            reason: "why, \"quoted\"".into(),
            time_s: 300.0,
            ticks: 3000,
            path_length_m: 1.5,
            length_m: 2.5,
            astar_m: f64::NAN,
            normalized_length: f64::NAN,
            hits: 1,
            leaves: 2,
            reversals: 3,
            contacts: 4,
            contact_ticks: 5,
            final_distance_m: 6.0,
            min_distance_m: 0.5,
        };
        let back = Row::from_values(row.columns().into_iter().map(|(_, v)| v).collect()).unwrap();
        assert_eq!(format!("{back:?}"), format!("{row:?}")); // NaN != NaN, so compare text
        assert!(Row::from_values(vec![]).is_err());
    }
}
