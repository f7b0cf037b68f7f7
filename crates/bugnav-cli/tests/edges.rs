//! Consistent edges of the CLI (issue 11): `run --out` refuses a folder that is not
//! empty unless `--force`; trajectories as Parquet hold what the CSV holds; times are
//! tick / rate without float noise; counts are pluralised right.

mod common;

use std::fs::File;

use arrow_array::{Array, Float64Array, Int64Array, StringArray};
use common::*;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

fn run_args<'a>(out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut v = vec!["run", "--algo", "alg2", "--time-limit", "30", "--out", out];
    v.push("--map");
    v.extend(extra);
    v
}

#[test]
fn run_refuses_a_folder_that_is_not_empty_unless_forced() {
    let d = tmp("edges-occupied");
    std::fs::create_dir_all(&d).unwrap();
    std::fs::write(d.join("notes.txt"), "mine").unwrap();
    let map = repo("examples/maps/room_box.toml");
    let out = d.to_str().unwrap();
    let o = bugnav(&run_args(out, &[&map]));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "an occupied --out was accepted");
    assert!(
        err.contains("--out") && err.contains("not empty") && err.contains("--force"),
        "{err}"
    );
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert_eq!(
        std::fs::read_dir(&d).unwrap().count(),
        1,
        "the refusal wrote something"
    );
    // With --force it writes beside the file and leaves it alone.
    ok(&bugnav(&[run_args(out, &[&map]), vec!["--force"]].concat()));
    assert_eq!(
        std::fs::read_to_string(d.join("notes.txt")).unwrap(),
        "mine"
    );
    assert!(d.join("trajectory.csv").exists() && d.join("summary.json").exists());
    // A second run into the same folder is refused too.
    assert!(!bugnav(&run_args(out, &[&map])).status.success());
    // A fresh folder (or one that does not exist yet) needs no --force.
    let fresh = tmp("edges-fresh");
    ok(&bugnav(&run_args(fresh.to_str().unwrap(), &[&map])));
    std::fs::remove_dir_all(&d).unwrap();
    std::fs::remove_dir_all(&fresh).unwrap();
}

#[test]
fn parquet_trajectories_hold_what_the_csv_holds() {
    let (c, p) = (tmp("edges-csv"), tmp("edges-parquet"));
    let map = repo("examples/maps/room_box.toml");
    ok(&bugnav(&run_args(c.to_str().unwrap(), &[&map])));
    ok(&bugnav(
        &[
            run_args(p.to_str().unwrap(), &[&map]),
            vec!["--trajectory-format", "parquet"],
        ]
        .concat(),
    ));
    assert!(!p.join("trajectory.csv").exists());
    let csv = std::fs::read_to_string(c.join("trajectory.csv")).unwrap();
    let lines: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    let reader =
        ParquetRecordBatchReaderBuilder::try_new(File::open(p.join("trajectory.parquet")).unwrap())
            .unwrap()
            .build()
            .unwrap();
    let mut k = 0;
    for batch in reader {
        let b = batch.unwrap();
        let col = |name: &str| b.column(b.schema().index_of(name).unwrap()).clone();
        let tick = col("tick");
        let tick = tick.as_any().downcast_ref::<Int64Array>().unwrap();
        let x = col("x");
        let x = x.as_any().downcast_ref::<Float64Array>().unwrap();
        let time = col("time_s");
        let time = time.as_any().downcast_ref::<Float64Array>().unwrap();
        let state = col("state");
        let state = state.as_any().downcast_ref::<StringArray>().unwrap();
        for j in 0..b.num_rows() {
            let l = &lines[k];
            assert_eq!(tick.value(j).to_string(), l[0]);
            assert_eq!(time.value(j), l[1].parse::<f64>().unwrap());
            assert_eq!(x.value(j), l[2].parse::<f64>().unwrap(), "x of row {k}");
            assert_eq!(state.value(j), l[8]);
            k += 1;
        }
    }
    assert_eq!(k, lines.len(), "the Parquet file has every row of the CSV");
    // Times are tick / rate: at 10 Hz at most one decimal, and always a decimal point.
    for l in &lines {
        let (_, frac) = l[1].split_once('.').expect("a decimal point");
        assert!(frac.len() == 1, "time_s = {}", l[1]);
    }
    std::fs::remove_dir_all(&c).unwrap();
    std::fs::remove_dir_all(&p).unwrap();
}

#[test]
fn sweep_trajectories_as_parquet_and_counts_in_words() {
    let d = tmp("edges-sweep");
    let study = d.join("one.toml");
    std::fs::create_dir_all(&d).unwrap();
    std::fs::write(
        &study,
        "name = \"one\"\ntime_limit = 20.0\n[[experiment]]\nname = \"e\"\nalgorithms = [\"com\"]\nenvironments = { generated = 1 }\n",
    )
    .unwrap();
    let out = d.join("out");
    let text = ok(&bugnav(&[
        "sweep",
        study.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--trajectories",
        "--trajectory-format",
        "parquet",
    ]));
    assert!(text.contains("e (1 environment x 1 trial)"), "{text}");
    assert!(out.join("trajectories/episode_000000.parquet").exists());
    std::fs::remove_dir_all(&d).unwrap();
}
