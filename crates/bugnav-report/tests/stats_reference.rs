//! Every statistic of the report against reference values computed independently with
//! numpy, scipy and statsmodels (`tests/reference/make_reference.py`).

use bugnav_core::rng::Pcg32;
use bugnav_report::stats::{bootstrap_mean_test, box_stats, logistic, ols, wilson};
use serde_json::Value;

fn load(name: &str) -> Value {
    let p = format!("{}/tests/reference/{name}", env!("CARGO_MANIFEST_DIR"));
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap()
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(f).collect()
}

fn close(a: f64, b: f64, tol: f64, what: &str) {
    assert!(
        (a - b).abs() <= tol * (1.0 + b.abs()),
        "{what}: {a} vs reference {b}"
    );
}

#[test]
fn wilson_intervals_match_statsmodels() {
    let (d, e) = (load("datasets.json"), load("expected.json"));
    for (case, exp) in d["wilson"]
        .as_array()
        .unwrap()
        .iter()
        .zip(e["wilson"].as_array().unwrap())
    {
        let (k, n) = (
            case["successes"].as_u64().unwrap(),
            case["n"].as_u64().unwrap(),
        );
        let (lo, hi) = wilson(k, n);
        close(lo, f(&exp["lo"]), 1e-12, &format!("Wilson low {k}/{n}"));
        close(hi, f(&exp["hi"]), 1e-12, &format!("Wilson high {k}/{n}"));
    }
}

#[test]
fn box_plots_match_the_tukey_hinge_reference() {
    let (d, e) = (load("datasets.json"), load("expected.json"));
    for (k, (case, exp)) in d["boxplot"]
        .as_array()
        .unwrap()
        .iter()
        .zip(e["boxplot"].as_array().unwrap())
        .enumerate()
    {
        let b = box_stats(&floats(&case["values"])).unwrap();
        for (ours, key) in [
            (b.median, "median"),
            (b.q1, "q1"),
            (b.q3, "q3"),
            (b.lower_whisker, "lower_whisker"),
            (b.upper_whisker, "upper_whisker"),
            (b.mean, "mean"),
        ] {
            close(ours, f(&exp[key]), 1e-12, &format!("box {k} {key}"));
        }
        assert_eq!(b.outliers, floats(&exp["outliers"]), "box {k} outliers");
    }
}

#[test]
fn ols_matches_statsmodels() {
    let (d, e) = (load("datasets.json"), load("expected.json"));
    for (k, (case, exp)) in d["ols"]
        .as_array()
        .unwrap()
        .iter()
        .zip(e["ols"].as_array().unwrap())
        .enumerate()
    {
        let l = ols(&floats(&case["x"]), &floats(&case["y"])).unwrap();
        close(l.slope, f(&exp["slope"]), 1e-9, &format!("OLS {k} slope"));
        close(
            l.intercept,
            f(&exp["intercept"]),
            1e-9,
            &format!("OLS {k} intercept"),
        );
        close(l.r2, f(&exp["r2"]), 1e-9, &format!("OLS {k} R^2"));
    }
}

#[test]
fn logistic_mle_and_mcfadden_match_statsmodels() {
    let (d, e) = (load("datasets.json"), load("expected.json"));
    for (k, (case, exp)) in d["logistic"]
        .as_array()
        .unwrap()
        .iter()
        .zip(e["logistic"].as_array().unwrap())
        .enumerate()
    {
        let y: Vec<bool> = case["y"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap() != 0.0)
            .collect();
        let l = logistic(&floats(&case["x"]), &y).unwrap();
        close(
            l.line.slope,
            f(&exp["slope"]),
            1e-6,
            &format!("logit {k} slope"),
        );
        close(
            l.line.intercept,
            f(&exp["intercept"]),
            1e-6,
            &format!("logit {k} intercept"),
        );
        close(
            l.loglik,
            f(&exp["llf"]),
            1e-9,
            &format!("logit {k} log-likelihood"),
        );
        close(
            l.loglik_null,
            f(&exp["llnull"]),
            1e-9,
            &format!("logit {k} null log-likelihood"),
        );
        close(
            l.line.r2,
            f(&exp["mcfadden_r2"]),
            1e-8,
            &format!("logit {k} McFadden R^2"),
        );
    }
}

#[test]
fn bootstrap_p_values_are_within_monte_carlo_error_of_the_reference() {
    let (d, e) = (load("datasets.json"), load("expected.json"));
    let resamples = 10_000u32;
    for key in ["bootstrap_mean", "bootstrap_success"] {
        for (k, (case, exp)) in d[key]
            .as_array()
            .unwrap()
            .iter()
            .zip(e[key].as_array().unwrap())
            .enumerate()
        {
            let (a, b) = (floats(&case["a"]), floats(&case["b"]));
            let (obs, p) = bootstrap_mean_test(&a, &b, resamples, &mut Pcg32::new(k as u64 + 1));
            close(
                obs,
                f(&exp["observed"]),
                1e-12,
                &format!("{key} {k} observed"),
            );
            let reference = f(&exp["p_value"]);
            // Monte-Carlo standard error of our p at 10 000 resamples; 4 of them, plus the
            // (1 + ...) / (1 + B) floor.
            let se = (reference * (1.0 - reference) / resamples as f64).sqrt();
            assert!(
                (p - reference).abs() <= 4.0 * se + 2.0 / resamples as f64,
                "{key} {k}: p {p} vs reference {reference} (se {se})"
            );
        }
    }
}

/// The proportion tests of the Conclusions section against the textbook formulas
/// evaluated independently (Python's `math.erfc`, 2026-12-15):
/// two-proportion z of 60/100 against 90/100; Cochran-Armitage z of 90, 80, 70 of 100 at
/// x = 0, 1, 2; the difference-in-differences z of 180 -> 120 against 180 -> 175 of 200;
/// the TOST p of 360/400 against 356/400 within 0.1.
#[test]
fn proportion_tests_match_the_textbook_formulas() {
    use bugnav_report::stats::{
        Count, cochran_armitage, drop_difference, equivalence, normal_cdf, two_proportion,
    };
    let c = |successes, n| Count { successes, n };
    let t = two_proportion(c(60, 100), c(90, 100));
    close(t.z, -4.898_979_485_566_357_5, 1e-12, "two-proportion z");
    close(
        t.p_below,
        4.816_785_043_215_45e-7,
        1e-18,
        "two-proportion p",
    );
    let t = cochran_armitage(&[0.0, 1.0, 2.0], &[c(90, 100), c(80, 100), c(70, 100)]);
    close(t.z, -3.535_533_905_932_737_3, 1e-12, "Cochran-Armitage z");
    close(
        t.p_below,
        2.034_760_087_224_799_5e-4,
        1e-15,
        "Cochran-Armitage p",
    );
    let t = drop_difference([c(180, 200), c(120, 200)], [c(180, 200), c(175, 200)]);
    close(
        t.z,
        5.345_224_838_248_488,
        1e-12,
        "difference-in-differences z",
    );
    let (_, p) = equivalence(c(360, 400), c(356, 400), 0.1);
    close(p, 1.644_349_925_160_891_8e-5, 1e-15, "TOST p");
    close(
        normal_cdf(-1.959_963_984_540_054),
        0.025,
        1e-15,
        "normal cdf",
    );
}
