//! Export of a map as an ARGoS experiment file (`.argos`), so an environment can be
//! cross-checked in the simulator the authors used: every wall a static box, the arena's
//! edges as four more, a foot-bot at the start and a second, motionless one as the
//! target "tower" (docs/as-run.md sections 1.3 and 5).
//!
//! The controller is a placeholder Lua controller with the sensors the paper's robot
//! used (proximity ring, positioning) and differential steering; ARGoS's foot-bot
//! proximity sensor is not the authors' modified 2 m range ring, which is in no public
//! repository.

use std::fmt::Write;

use bugnav_sim::Map;
use bugnav_sim::map::Wall;

/// Settings of the exported experiment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArgosOptions {
    /// Height of the wall boxes, m (the authors: 0.5).
    pub wall_height: f64,
    /// Experiment length, s (the protocol: 300).
    pub length: f64,
    /// Control ticks per second (10).
    pub ticks_per_second: u32,
}

impl Default for ArgosOptions {
    fn default() -> Self {
        ArgosOptions {
            wall_height: 0.5,
            length: 300.0,
            ticks_per_second: 10,
        }
    }
}

fn wall_box(out: &mut String, id: &str, center: [f64; 2], size: [f64; 2], angle: f64, height: f64) {
    let _ = writeln!(
        out,
        r#"    <box id="{id}" size="{},{},{height}" movable="false">
      <body position="{},{},0" orientation="{},0,0" />
    </box>"#,
        size[0],
        size[1],
        center[0],
        center[1],
        angle.to_degrees()
    );
}

/// The `.argos` XML of `map`.
///
/// ```
/// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/maps/room_box.toml");
/// let xml = bugnav_env::argos::to_argos(&bugnav_sim::Map::load(path).unwrap(), &Default::default());
/// assert!(xml.contains("<foot-bot id=\"bot0\"") && xml.contains("<box id=\"wall_0\""));
/// ```
pub fn to_argos(map: &Map, opts: &ArgosOptions) -> String {
    let (min, max) = (map.arena.min, map.arena.max);
    let (w, h) = (max[0] - min[0], max[1] - min[1]);
    let center = [(min[0] + max[0]) / 2.0, (min[1] + max[1]) / 2.0];
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<?xml version="1.0" ?>
<!-- {} : exported by bugnav {} -->
<argos-configuration>
  <framework>
    <system threads="0" />
    <experiment length="{}" ticks_per_second="{}" random_seed="312" />
  </framework>
  <controllers>
    <lua_controller id="bugnav_placeholder">
      <actuators>
        <differential_steering implementation="default" />
      </actuators>
      <sensors>
        <footbot_proximity implementation="default" show_rays="true" />
        <positioning implementation="default" />
      </sensors>
      <params />
    </lua_controller>
  </controllers>
  <arena size="{},{},2" center="{},{},0.5">"#,
        map.name.replace("--", "-"),
        env!("CARGO_PKG_VERSION"),
        opts.length,
        opts.ticks_per_second,
        w + 0.2,
        h + 0.2,
        center[0],
        center[1]
    );
    let t = 0.1;
    for (k, (c, size)) in [
        ([center[0], min[1] - t / 2.0], [w + 2.0 * t, t]),
        ([center[0], max[1] + t / 2.0], [w + 2.0 * t, t]),
        ([min[0] - t / 2.0, center[1]], [t, h]),
        ([max[0] + t / 2.0, center[1]], [t, h]),
    ]
    .into_iter()
    .enumerate()
    {
        wall_box(
            &mut s,
            &format!("arena_edge_{k}"),
            c,
            size,
            0.0,
            opts.wall_height,
        );
    }
    for (k, wall) in map.walls.iter().enumerate() {
        match *wall {
            Wall::Box {
                center,
                size,
                angle,
            } => wall_box(
                &mut s,
                &format!("wall_{k}"),
                center,
                size,
                angle,
                opts.wall_height,
            ),
            Wall::Segment { from, to } => {
                let (dx, dy) = (to[0] - from[0], to[1] - from[1]);
                let c = [(from[0] + to[0]) / 2.0, (from[1] + to[1]) / 2.0];
                wall_box(
                    &mut s,
                    &format!("wall_{k}"),
                    c,
                    [libm::hypot(dx, dy), 0.02],
                    libm::atan2(dy, dx),
                    opts.wall_height,
                );
            }
        }
    }
    let (sp, st) = (map.start.position, map.target.position);
    let _ = writeln!(
        s,
        r#"    <foot-bot id="bot0">
      <body position="{},{},0" orientation="{},0,0" />
      <controller config="bugnav_placeholder" />
    </foot-bot>
    <foot-bot id="bot1">
      <body position="{},{},0" orientation="-90,0,0" />
      <controller config="bugnav_placeholder" />
    </foot-bot>
  </arena>
  <physics_engines>
    <dynamics2d id="dyn2d" />
  </physics_engines>
  <media />
</argos-configuration>"#,
        sp[0],
        sp[1],
        map.start.heading.to_degrees(),
        st[0],
        st[1]
    );
    s
}
