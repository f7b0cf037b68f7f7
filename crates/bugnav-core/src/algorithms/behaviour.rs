//! Every built-in behaviour, built by name in one place.
//!
//! The simulator's registry (`bugnav-sim`), the C interface (`bugnav-ffi`) and the
//! firmware all make their controllers here, so that a behaviour is constructed one way
//! only: a run in the simulator and the same run on a microcontroller start from the
//! same state, bit for bit. [`Algorithm`] names the behaviours (their registered names,
//! as the paper and docs/survey.md call them); [`Behaviour`] holds one of them, without
//! a heap: its size is that of the largest behaviour ([`super::MAX_STATE_BYTES`] at most),
//! so that a caller can reserve one block for any of them.

use crate::algorithms::common::RecognitionFailures;
use crate::algorithms::{
    alg1::Alg1,
    alg2::Alg2,
    bug1::Bug1,
    bug2::Bug2,
    bug2_original::Bug2Original,
    cautiousbug::CautiousBug,
    com::{Com, Variant},
    distbug::DistBug,
    fuzzybug::FuzzyBug,
    ibug::IBug,
    insertbug,
    pledge::Pledge,
    random_walk::RandomWalk,
    randombug::RandomBug,
    rev1::Rev1,
    rev2::Rev2,
    sgba::Sgba,
    tangentbug::TangentBug,
    tangentbug_look,
    visbug21::VisBug21,
    wedgebug::{Looking, WedgeBug},
    wf::{StartState, WallFollowOnly},
};
use crate::controller::{Controller, Events, Observation, Twist};
use crate::real::Real;
use crate::sensors::Side;
use crate::wall_follower::{AS_RUN_TICKS_PER_SECOND, FollowerConstants};

/// A built-in behaviour, by name. The discriminants are the behaviours' numbers in the
/// C interface (`BUGNAV_ALGO_*` of `bugnav.h`): never renumber, only append.
///
/// ```
/// use bugnav_core::algorithms::behaviour::Algorithm;
/// assert_eq!(Algorithm::from_name("alg2"), Some(Algorithm::Alg2));
/// assert_eq!(Algorithm::Alg2.name(), "alg2");
/// assert_eq!(Algorithm::from_id(Algorithm::Alg2 as u32), Some(Algorithm::Alg2));
/// assert_eq!(Algorithm::from_name("bug9"), None);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u32)]
pub enum Algorithm {
    /// `wf`: wall following only (paper section 3.3).
    Wf = 0,
    /// `com`: Com, the "common sense" algorithm (paper Alg. 1).
    Com = 1,
    /// `com1`: Com1, Class1 (paper Alg. 2).
    Com1 = 2,
    /// `bug2`: Bug2 as the paper ran it (paper Alg. 3).
    Bug2 = 3,
    /// `alg1`: Alg1 (paper Alg. 4).
    Alg1 = 4,
    /// `alg2`: Alg2 (paper Alg. 5).
    Alg2 = 5,
    /// `bug1`: Bug1 (docs/survey.md).
    Bug1 = 6,
    /// `bug2-original`: Bug2 with Lumelsky's semantics.
    Bug2Original = 7,
    /// `distbug`: DistBug, basic.
    DistBug = 8,
    /// `rev1`: Rev1.
    Rev1 = 9,
    /// `rev2`: Rev2.
    Rev2 = 10,
    /// `pledge`: the Pledge algorithm.
    Pledge = 11,
    /// `random-walk`: the random walker.
    RandomWalk = 12,
    /// `ibug`: IBug, the intensity bug.
    IBug = 13,
    /// `sgba`: SGBA, one robot, bearing mode.
    Sgba = 14,
    /// `tangentbug`: TangentBug on the omnidirectional ring.
    TangentBug = 15,
    /// `tangentbug-look`: TangentBug on the wedge robot, with look-around.
    TangentBugLook = 16,
    /// `wedgebug`: WedgeBug.
    WedgeBug = 17,
    /// `insertbug`: InsertBug (omnidirectional).
    InsertBug = 18,
    /// `visbug21`: VisBug-21 (omnidirectional).
    VisBug21 = 19,
    /// `randombug`: RandomBug (omnidirectional).
    RandomBug = 20,
    /// `cautiousbug`: CautiousBug.
    CautiousBug = 21,
    /// `fuzzybug`: FuzzyBug.
    FuzzyBug = 22,
}

impl Algorithm {
    /// Every built-in behaviour, in the order of their numbers (and of `bugnav algos`).
    pub const ALL: [Algorithm; 23] = [
        Algorithm::Wf,
        Algorithm::Com,
        Algorithm::Com1,
        Algorithm::Bug2,
        Algorithm::Alg1,
        Algorithm::Alg2,
        Algorithm::Bug1,
        Algorithm::Bug2Original,
        Algorithm::DistBug,
        Algorithm::Rev1,
        Algorithm::Rev2,
        Algorithm::Pledge,
        Algorithm::RandomWalk,
        Algorithm::IBug,
        Algorithm::Sgba,
        Algorithm::TangentBug,
        Algorithm::TangentBugLook,
        Algorithm::WedgeBug,
        Algorithm::InsertBug,
        Algorithm::VisBug21,
        Algorithm::RandomBug,
        Algorithm::CautiousBug,
        Algorithm::FuzzyBug,
    ];

    /// The registered name (the CLI's `--algo`, study files, `bugnav algos`).
    pub const fn name(self) -> &'static str {
        match self {
            Algorithm::Wf => "wf",
            Algorithm::Com => "com",
            Algorithm::Com1 => "com1",
            Algorithm::Bug2 => "bug2",
            Algorithm::Alg1 => "alg1",
            Algorithm::Alg2 => "alg2",
            Algorithm::Bug1 => "bug1",
            Algorithm::Bug2Original => "bug2-original",
            Algorithm::DistBug => "distbug",
            Algorithm::Rev1 => "rev1",
            Algorithm::Rev2 => "rev2",
            Algorithm::Pledge => "pledge",
            Algorithm::RandomWalk => "random-walk",
            Algorithm::IBug => "ibug",
            Algorithm::Sgba => "sgba",
            Algorithm::TangentBug => "tangentbug",
            Algorithm::TangentBugLook => "tangentbug-look",
            Algorithm::WedgeBug => "wedgebug",
            Algorithm::InsertBug => "insertbug",
            Algorithm::VisBug21 => "visbug21",
            Algorithm::RandomBug => "randombug",
            Algorithm::CautiousBug => "cautiousbug",
            Algorithm::FuzzyBug => "fuzzybug",
        }
    }

    /// The behaviour registered as `name`, if it is a built-in one.
    pub fn from_name(name: &str) -> Option<Algorithm> {
        Algorithm::ALL.into_iter().find(|a| a.name() == name)
    }

    /// The behaviour numbered `id` (its discriminant), if there is one.
    pub fn from_id(id: u32) -> Option<Algorithm> {
        Algorithm::ALL.get(usize::try_from(id).ok()?).copied()
    }

    /// True if the behaviour needs the omnidirectional ring
    /// ([`Observation::ring`] not empty): TangentBug, InsertBug, VisBug-21, RandomBug.
    pub const fn needs_ring(self) -> bool {
        matches!(
            self,
            Algorithm::TangentBug
                | Algorithm::InsertBug
                | Algorithm::VisBug21
                | Algorithm::RandomBug
        )
    }
}

/// What a behaviour is built from: exactly what the simulator's registry passes.
///
/// ```
/// use bugnav_core::algorithms::behaviour::BuildParams;
/// let p = BuildParams { seed: 7, ..BuildParams::AS_RUN };
/// assert_eq!(p.tick_rate, 10.0);
/// assert!(p.check().is_ok());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BuildParams {
    /// Seed of the controller's own random streams (RANSAC, recognition failures).
    pub seed: u64,
    /// Hit-point recognition failures **per control tick** of [`BuildParams::tick_rate`]
    /// (the simulator converts the as-run levels per 0.1 s tick: its
    /// `ControllerParams::recognition_per_tick`). Read by the bugs that match stored
    /// points; the others ignore it.
    pub recognition: RecognitionFailures,
    /// Control ticks per second: the follower's timers, stated for the authors' 10 Hz,
    /// are converted to this rate ([`FollowerConstants::at_tick_rate`]).
    pub tick_rate: Real,
}

impl BuildParams {
    /// Seed 0, perfect recognition, the authors' 10 Hz.
    pub const AS_RUN: BuildParams = BuildParams {
        seed: 0,
        recognition: RecognitionFailures::NONE,
        tick_rate: AS_RUN_TICKS_PER_SECOND,
    };

    /// Checks what a caller outside the simulator may get wrong: a tick rate that is
    /// not a positive finite number, or a probability outside [0, 1] (NaN included).
    /// Such values would not panic, but would silently run a meaningless controller.
    ///
    /// ```
    /// use bugnav_core::algorithms::behaviour::{BadParameter, BuildParams};
    /// let p = BuildParams { tick_rate: 0.0, ..BuildParams::AS_RUN };
    /// assert_eq!(p.check(), Err(BadParameter::TickRate));
    /// ```
    pub fn check(&self) -> Result<(), BadParameter> {
        let probability = |p: Real| (0.0..=1.0).contains(&p);
        if !(self.tick_rate.is_finite() && self.tick_rate > 0.0) {
            return Err(BadParameter::TickRate);
        }
        if !probability(self.recognition.false_positive) {
            return Err(BadParameter::FalsePositive);
        }
        if !probability(self.recognition.false_negative) {
            return Err(BadParameter::FalseNegative);
        }
        Ok(())
    }

    /// The follower constants `base` at this tick rate.
    fn follower(&self, base: FollowerConstants) -> FollowerConstants {
        base.at_tick_rate(self.tick_rate)
    }
}

impl Default for BuildParams {
    fn default() -> Self {
        BuildParams::AS_RUN
    }
}

/// A build parameter out of its domain ([`BuildParams::check`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum BadParameter {
    /// The tick rate is not a positive finite number.
    #[error("the tick rate must be a positive finite number of ticks per second")]
    TickRate,
    /// The false-positive probability is not in [0, 1].
    #[error("the false-positive probability must be in [0, 1]")]
    FalsePositive,
    /// The false-negative probability is not in [0, 1].
    #[error("the false-negative probability must be in [0, 1]")]
    FalseNegative,
}

/// Why [`Behaviour::new`] made nothing.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum BuildError {
    /// No built-in behaviour has that name.
    #[error("unknown algorithm (see Algorithm::ALL for the names)")]
    UnknownAlgorithm,
    /// A parameter is out of its domain.
    #[error(transparent)]
    BadParameter(#[from] BadParameter),
}

/// One built-in behaviour's whole state: the controller a robot carries.
///
/// Why an enum rather than `dyn Controller`: it needs no heap and no vtable, has one
/// size for every behaviour (a C caller reserves `size_of::<Behaviour>()` once), and its
/// [`Controller`] implementation is an exhaustive `match`, so a behaviour added to
/// [`Algorithm`] cannot be forgotten here.
///
/// ```
/// use bugnav_core::{Controller, Observation};
/// use bugnav_core::algorithms::behaviour::{Algorithm, Behaviour, BuildParams};
/// let mut b = Behaviour::build(Algorithm::Bug2, &BuildParams { seed: 3, ..BuildParams::AS_RUN });
/// let cmd = b.step(&Observation::empty());
/// assert!(cmd.v > 0.0); // the target is straight ahead
/// assert_eq!(b.algorithm(), Algorithm::Bug2);
/// ```
#[derive(Clone, Debug)]
pub enum Behaviour {
    /// `wf`.
    Wf(WallFollowOnly),
    /// `com`.
    Com(Com),
    /// `com1` (Com's Com1 variant).
    Com1(Com),
    /// `bug2`.
    Bug2(Bug2),
    /// `alg1`.
    Alg1(Alg1),
    /// `alg2`.
    Alg2(Alg2),
    /// `bug1`.
    Bug1(Bug1),
    /// `bug2-original`.
    Bug2Original(Bug2Original),
    /// `distbug`.
    DistBug(DistBug),
    /// `rev1`.
    Rev1(Rev1),
    /// `rev2`.
    Rev2(Rev2),
    /// `pledge`.
    Pledge(Pledge),
    /// `random-walk`.
    RandomWalk(RandomWalk),
    /// `ibug`.
    IBug(IBug),
    /// `sgba`.
    Sgba(Sgba),
    /// `tangentbug`.
    TangentBug(TangentBug),
    /// `tangentbug-look` (WedgeBug looking all round).
    TangentBugLook(WedgeBug),
    /// `wedgebug`.
    WedgeBug(WedgeBug),
    /// `insertbug` (TangentBug with inserted waypoints).
    InsertBug(TangentBug),
    /// `visbug21`.
    VisBug21(VisBug21),
    /// `randombug`.
    RandomBug(RandomBug),
    /// `cautiousbug`.
    CautiousBug(CautiousBug),
    /// `fuzzybug`.
    FuzzyBug(FuzzyBug),
}

/// One behaviour's step, out of line: a dispatch that inlined every behaviour's step
/// would have one stack frame as large as all their locals together (696 bytes on the
/// Cortex-M4F at opt-level 3); so each behaviour's step keeps a frame of its own
/// (docs/embedded.md, "Footprint"). The call is the same.
#[inline(never)]
fn step_apart<C: Controller>(c: &mut C, obs: &Observation) -> Twist {
    c.step(obs)
}

/// Calls `$body` with `$c` bound to the behaviour inside `$self`, whichever it is.
macro_rules! each {
    ($self:expr, $c:ident => $body:expr) => {
        match $self {
            Behaviour::Wf($c) => $body,
            Behaviour::Com($c) => $body,
            Behaviour::Com1($c) => $body,
            Behaviour::Bug2($c) => $body,
            Behaviour::Alg1($c) => $body,
            Behaviour::Alg2($c) => $body,
            Behaviour::Bug1($c) => $body,
            Behaviour::Bug2Original($c) => $body,
            Behaviour::DistBug($c) => $body,
            Behaviour::Rev1($c) => $body,
            Behaviour::Rev2($c) => $body,
            Behaviour::Pledge($c) => $body,
            Behaviour::RandomWalk($c) => $body,
            Behaviour::IBug($c) => $body,
            Behaviour::Sgba($c) => $body,
            Behaviour::TangentBug($c) => $body,
            Behaviour::TangentBugLook($c) => $body,
            Behaviour::WedgeBug($c) => $body,
            Behaviour::InsertBug($c) => $body,
            Behaviour::VisBug21($c) => $body,
            Behaviour::RandomBug($c) => $body,
            Behaviour::CautiousBug($c) => $body,
            Behaviour::FuzzyBug($c) => $body,
        }
    };
}

impl Behaviour {
    /// A fresh controller of `algorithm` for one run: the one construction of every
    /// built-in behaviour. WF-only keeps the wall on its left, starts by turning to the
    /// target and runs the WF-only follower constants; every other behaviour runs the
    /// bugs' constants; Rev1 and Rev2 follow their first hit point with the wall on the
    /// left; the bugs that match stored points get `params.recognition`.
    ///
    /// ```
    /// use bugnav_core::Controller;
    /// use bugnav_core::algorithms::behaviour::{Algorithm, Behaviour, BuildParams};
    /// for a in Algorithm::ALL {
    ///     let b = Behaviour::build(a, &BuildParams::AS_RUN);
    ///     assert_eq!(b.algorithm(), a);
    ///     assert!(!b.state_label().is_empty());
    /// }
    /// ```
    // Inline, so that a caller that builds one behaviour known at compile time (a
    // firmware that carries one) links that behaviour's code only.
    #[inline]
    pub fn build(algorithm: Algorithm, params: &BuildParams) -> Behaviour {
        let bugs = params.follower(FollowerConstants::BUGS);
        let seed = params.seed;
        let failures = params.recognition;
        match algorithm {
            Algorithm::Wf => Behaviour::Wf(WallFollowOnly::new(
                Side::Left,
                StartState::RotateToGoal,
                params.follower(FollowerConstants::WF_ONLY),
            )),
            Algorithm::Com => Behaviour::Com(Com::new(Variant::Com, bugs, seed)),
            Algorithm::Com1 => Behaviour::Com1(Com::new(Variant::Com1, bugs, seed)),
            Algorithm::Bug2 => Behaviour::Bug2(Bug2::new(bugs, seed)),
            Algorithm::Alg1 => Behaviour::Alg1(Alg1::new(bugs, failures, seed)),
            Algorithm::Alg2 => Behaviour::Alg2(Alg2::new(bugs, failures, seed)),
            Algorithm::Bug1 => Behaviour::Bug1(Bug1::new(bugs, failures, seed)),
            Algorithm::Bug2Original => {
                Behaviour::Bug2Original(Bug2Original::new(bugs, failures, seed))
            }
            Algorithm::DistBug => Behaviour::DistBug(DistBug::new(bugs, failures, seed)),
            Algorithm::Rev1 => Behaviour::Rev1(Rev1::new(bugs, Side::Left, failures, seed)),
            Algorithm::Rev2 => Behaviour::Rev2(Rev2::new(bugs, Side::Left, failures, seed)),
            Algorithm::Pledge => Behaviour::Pledge(Pledge::new(bugs, seed)),
            Algorithm::RandomWalk => Behaviour::RandomWalk(RandomWalk::new(bugs, seed)),
            Algorithm::IBug => Behaviour::IBug(IBug::new(bugs, seed)),
            Algorithm::Sgba => Behaviour::Sgba(Sgba::new(bugs)),
            Algorithm::TangentBug => Behaviour::TangentBug(TangentBug::new(bugs, seed)),
            Algorithm::TangentBugLook => {
                Behaviour::TangentBugLook(tangentbug_look::new(bugs, seed))
            }
            Algorithm::WedgeBug => {
                Behaviour::WedgeBug(WedgeBug::new(bugs, Looking::OnDemand, seed))
            }
            Algorithm::InsertBug => Behaviour::InsertBug(insertbug::new(bugs, seed)),
            Algorithm::VisBug21 => Behaviour::VisBug21(VisBug21::new(bugs, seed)),
            Algorithm::RandomBug => Behaviour::RandomBug(RandomBug::new(bugs, seed)),
            Algorithm::CautiousBug => Behaviour::CautiousBug(CautiousBug::new(bugs, seed)),
            Algorithm::FuzzyBug => Behaviour::FuzzyBug(FuzzyBug::new(bugs, seed)),
        }
    }

    /// [`Behaviour::build`] from a registered name, with the parameters checked
    /// ([`BuildParams::check`]): for callers outside the simulator, such as the C
    /// interface, whose inputs nobody has validated.
    ///
    /// ```
    /// use bugnav_core::algorithms::behaviour::{Behaviour, BuildError, BuildParams};
    /// assert!(Behaviour::new("tangentbug", &BuildParams::AS_RUN).is_ok());
    /// assert_eq!(Behaviour::new("bug9", &BuildParams::AS_RUN).unwrap_err(), BuildError::UnknownAlgorithm);
    /// ```
    pub fn new(name: &str, params: &BuildParams) -> Result<Behaviour, BuildError> {
        let algorithm = Algorithm::from_name(name).ok_or(BuildError::UnknownAlgorithm)?;
        params.check()?;
        Ok(Behaviour::build(algorithm, params))
    }

    /// Which behaviour this is.
    pub const fn algorithm(&self) -> Algorithm {
        match self {
            Behaviour::Wf(_) => Algorithm::Wf,
            Behaviour::Com(_) => Algorithm::Com,
            Behaviour::Com1(_) => Algorithm::Com1,
            Behaviour::Bug2(_) => Algorithm::Bug2,
            Behaviour::Alg1(_) => Algorithm::Alg1,
            Behaviour::Alg2(_) => Algorithm::Alg2,
            Behaviour::Bug1(_) => Algorithm::Bug1,
            Behaviour::Bug2Original(_) => Algorithm::Bug2Original,
            Behaviour::DistBug(_) => Algorithm::DistBug,
            Behaviour::Rev1(_) => Algorithm::Rev1,
            Behaviour::Rev2(_) => Algorithm::Rev2,
            Behaviour::Pledge(_) => Algorithm::Pledge,
            Behaviour::RandomWalk(_) => Algorithm::RandomWalk,
            Behaviour::IBug(_) => Algorithm::IBug,
            Behaviour::Sgba(_) => Algorithm::Sgba,
            Behaviour::TangentBug(_) => Algorithm::TangentBug,
            Behaviour::TangentBugLook(_) => Algorithm::TangentBugLook,
            Behaviour::WedgeBug(_) => Algorithm::WedgeBug,
            Behaviour::InsertBug(_) => Algorithm::InsertBug,
            Behaviour::VisBug21(_) => Algorithm::VisBug21,
            Behaviour::RandomBug(_) => Algorithm::RandomBug,
            Behaviour::CautiousBug(_) => Algorithm::CautiousBug,
            Behaviour::FuzzyBug(_) => Algorithm::FuzzyBug,
        }
    }
}

impl Controller for Behaviour {
    fn step(&mut self, obs: &Observation) -> Twist {
        each!(self, c => step_apart(c, obs))
    }

    fn state_label(&self) -> &'static str {
        each!(self, c => c.state_label())
    }

    fn events(&self) -> Events {
        each!(self, c => c.events())
    }

    fn unreachable(&self) -> bool {
        each!(self, c => c.unreachable())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_numbers_round_trip_and_are_unique() {
        for (i, a) in Algorithm::ALL.into_iter().enumerate() {
            assert_eq!(a as usize, i, "{} is out of order", a.name());
            assert_eq!(Algorithm::from_name(a.name()), Some(a));
            assert_eq!(Algorithm::from_id(i as u32), Some(a));
        }
        assert_eq!(Algorithm::from_id(Algorithm::ALL.len() as u32), None);
        assert_eq!(Algorithm::from_id(u32::MAX), None);
    }

    #[test]
    fn the_state_sizes_table_lists_the_same_names_in_the_same_order() {
        let names: [&str; 23] = Algorithm::ALL.map(Algorithm::name);
        for (i, (n, _)) in super::super::STATE_BYTES.iter().enumerate() {
            assert_eq!(*n, names[i]);
        }
        assert_eq!(super::super::STATE_BYTES.len(), names.len());
    }

    #[test]
    fn a_behaviour_fits_in_max_state_bytes_plus_its_tag_and_needs_no_drop() {
        assert!(core::mem::size_of::<Behaviour>() <= super::super::MAX_STATE_BYTES + 8);
        assert!(!core::mem::needs_drop::<Behaviour>());
    }

    #[test]
    fn bad_parameters_are_refused() {
        let nan = BuildParams {
            recognition: RecognitionFailures {
                false_negative: Real::NAN,
                ..RecognitionFailures::NONE
            },
            ..BuildParams::AS_RUN
        };
        assert_eq!(nan.check(), Err(BadParameter::FalseNegative));
        let fp = BuildParams {
            recognition: RecognitionFailures {
                false_positive: 1.5,
                ..RecognitionFailures::NONE
            },
            ..BuildParams::AS_RUN
        };
        assert_eq!(
            Behaviour::new("alg2", &fp).unwrap_err(),
            BuildError::BadParameter(BadParameter::FalsePositive)
        );
        for rate in [Real::INFINITY, -10.0, Real::NAN] {
            let p = BuildParams {
                tick_rate: rate,
                ..BuildParams::AS_RUN
            };
            assert_eq!(p.check(), Err(BadParameter::TickRate));
        }
    }
}
