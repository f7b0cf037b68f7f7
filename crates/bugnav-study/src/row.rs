//! One row of results per episode, and the one column list that both the CSV and the
//! Parquet writers use.
//!
//! Each column has one type that every reader agrees on (docs/results.md): counts are
//! signed 64-bit integers (so `hits - leaves` can go below zero in pandas, polars and
//! DuckDB alike), floats are always written as floats (`0.0`, never `0`), and the
//! 64-bit seeds are written as their bits read as a signed 64-bit integer: half of them
//! do not fit an `i64` as unsigned numbers, and an unsigned column is read differently
//! by each tool (pandas `uint64`, polars `i64` that fails, DuckDB `UBIGINT`/`HUGEINT`).

use crate::study::NoiseLevels;

/// A typed cell of a row.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// Text.
    Str(String),
    /// Integer (a count or an index; signed 64-bit in Parquet).
    I64(i64),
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
    /// The noise axis this row's cell stands for (see [`crate::study::Experiment::noise_label`]).
    pub noise_axis: String,
    /// The cell's level on [`Row::noise_axis`] (0.0 for `none`, NaN for a combination).
    pub noise_level: f64,
    /// Seed of the controller's streams.
    pub controller_seed: u64,
    /// Seed of the noise streams.
    pub noise_seed: u64,
    /// `reached_goal`, `time_limit` or `unreachable`.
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
            ("episode", I64(count(self.episode))),
            ("environment", Str(self.environment.clone())),
            ("env_index", I64(count(self.env_index))),
            ("algorithm", Str(self.algorithm.clone())),
            ("trial", I64(count(self.trial))),
        ];
        c.extend(self.noise.named().iter().map(|(k, v)| (*k, F64(*v))));
        c.extend([
            ("noise_axis", Str(self.noise_axis.clone())),
            ("noise_level", F64(self.noise_level)),
            ("controller_seed", I64(seed_bits(self.controller_seed))),
            ("noise_seed", I64(seed_bits(self.noise_seed))),
            ("outcome", Str(self.outcome.clone())),
            ("success", Bool(self.success)),
            ("reason", Str(self.reason.clone())),
            ("time_s", F64(self.time_s)),
            ("ticks", I64(count(self.ticks))),
            ("path_length_m", F64(self.path_length_m)),
            ("length_m", F64(self.length_m)),
            ("astar_m", F64(self.astar_m)),
            ("normalized_length", F64(self.normalized_length)),
            ("hits", I64(count(self.hits))),
            ("leaves", I64(count(self.leaves))),
            ("reversals", I64(count(self.reversals))),
            ("contacts", I64(count(self.contacts))),
            ("contact_ticks", I64(count(self.contact_ticks))),
            ("final_distance_m", F64(self.final_distance_m)),
            ("min_distance_m", F64(self.min_distance_m)),
        ]);
        c
    }
}

/// A count as the signed integer the files hold. Counts are bounded far below
/// `i64::MAX` (at most 10^7 ticks an episode and episodes a study), so this never saturates
/// in practice; it saturates rather than wraps if it ever did.
fn count(x: u64) -> i64 {
    i64::try_from(x).unwrap_or(i64::MAX)
}

/// A seed as the files hold it: its 64 bits read as a signed integer (in numpy,
/// `np.int64(s).view(np.uint64)` gives the unsigned seed back).
pub fn seed_bits(seed: u64) -> i64 {
    seed as i64
}

/// The inverse of [`seed_bits`].
pub fn seed_from_bits(bits: i64) -> u64 {
    bits as u64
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
            Value::I64(x) => {
                u64::try_from(x).map_err(|_| RowError(format!("expected a count, found {x}")))
            }
            other => Err(RowError(format!("expected an integer, found {other:?}"))),
        };
        let seed = |v: Value| match v {
            Value::I64(x) => Ok(seed_from_bits(x)),
            other => Err(RowError(format!("expected a seed, found {other:?}"))),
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
            noise_axis: s(next())?,
            noise_level: f(next())?,
            controller_seed: seed(next())?,
            noise_seed: seed(next())?,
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
            noise_axis: "odometry_sigma=0.1+velocity_sigma=0.2".into(),
            noise_level: f64::NAN,
            controller_seed: u64::MAX,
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
        assert_eq!(seed_bits(u64::MAX), -1);
        for s in [0, 1, u64::MAX, 1 << 63, 0x0123_4567_89ab_cdef] {
            assert_eq!(seed_from_bits(seed_bits(s)), s);
        }
    }
}
