//! Prints the strength bins of Figures 4 and 7 and the ρ0 points of Figure 8 from the saved
//! frames: `cargo run --release --example pair_bins_summary -- data`.
fn main() {
    let data = std::env::args().nth(1).unwrap_or_else(|| "data".into());
    let f = adapref::analysis::RlhfFrames::read(&data).expect("frames");
    for m in ["pref", "ada-pref", "ada-pref-quad"] {
        let bins = adapref::analysis::pair_bins(&f.pairs, "seg1", "ant", m, 5).expect("bins");
        println!("{m}");
        for b in bins {
            println!("  strength {:8.3}  tau {:.3}  learned gap {:8.3}", b.0, b.1, b.2);
        }
    }
    let plot = adapref::figures::SensitivityPlot {
        curves: &f.curves,
        sets: &["seg1", "rho0"],
        env: "ant",
        title: "",
    };
    let (ada, pref) = plot.points().expect("points");
    for p in ada {
        println!("rho0 {}: {:.1} ± {:.1} ({} seeds)", p.0, p.1, p.2, p.3);
    }
    println!("pref: {pref:?}");
}
