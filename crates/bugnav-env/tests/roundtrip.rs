//! Round trips through the file formats preserve the occupancy raster exactly.

use std::path::PathBuf;

use bugnav_env::generator::{GeneratorParams, generate};
use bugnav_env::load::{ExportOptions, ImportOptions, load_map, save_map};
use bugnav_env::raster::rasterize;
use bugnav_sim::Map;

fn maps() -> Vec<Map> {
    let mut maps: Vec<Map> = ["room_box", "one_wall", "com_trap", "reversal", "mirrored_g"]
        .iter()
        .map(|n| {
            Map::load(format!(
                "{}/../../examples/maps/{n}.toml",
                env!("CARGO_MANIFEST_DIR")
            ))
            .unwrap()
        })
        .collect();
    maps.extend((0..20).map(|s| generate(&GeneratorParams::default(), s).unwrap()));
    maps
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("bugnav-env-rt-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

#[test]
fn native_to_map_server_to_native_and_native_to_png_to_native_keep_the_raster() {
    for (k, map) in maps().iter().enumerate() {
        let raster = rasterize(map, 0.1).unwrap();
        for ext in ["yaml", "png"] {
            let path = tmp(&format!("map{k}.{ext}"));
            save_map(&path, map, &ExportOptions::default()).unwrap();
            let back = load_map(&path, &ImportOptions::default()).unwrap();
            assert_eq!(
                rasterize(&back, 0.1).unwrap(),
                raster,
                "map {k} ({}) through .{ext}",
                map.name
            );
            assert_eq!(back.start, map.start, "map {k} through .{ext}");
            assert_eq!(back.target.position, map.target.position);
        }
    }
}

#[test]
fn unknown_and_write_only_formats_are_refused() {
    let e = load_map("plan.docx".as_ref(), &ImportOptions::default()).unwrap_err();
    assert!(
        e.to_string().contains("plan.docx") && e.to_string().contains("unknown map format"),
        "{e}"
    );
    let e = load_map("world.argos".as_ref(), &ImportOptions::default()).unwrap_err();
    assert!(e.to_string().contains("cannot read"), "{e}");
}
