//! Identify ARX models of orders 1..8 from a CSV record and pick one (what `aeroctl arx` does).
//!
//! Run: `cargo run -p sysid --example arx_from_csv [FILE.csv [dt]]`; without arguments a record
//! of a lightly damped two-mode system is generated, written to a temporary CSV and read back.

use sysid::{amplitude_spectrum, select_order, sweep, IoData, OrderSelection, SweepOptions};

fn generated_record() -> IoData {
    // One pole pair 0.95 e^{±0.2i} (y_{k+2} = a_1 y_{k+1} + a_0 y_k + 0.5 u_{k+1} + 0.2 u_k),
    // deterministic chirp input.
    let (r, th) = (0.95_f64, 0.2_f64);
    let (a1, a0) = (2.0 * r * th.cos(), -r * r);
    let t = 4000;
    let u: Vec<f64> = (0..t).map(|k| ((k * k) as f64 * 1e-3).sin()).collect();
    let mut y = vec![0.0; t];
    for k in 0..t - 2 {
        y[k + 2] = a1 * y[k + 1] + a0 * y[k] + 0.5 * u[k + 1] + 0.2 * u[k];
    }
    // Small deterministic pseudo-random measurement noise: without it, every order above 2 is
    // exactly rank deficient (an over-parameterized noise-free ARX regressor has a null space).
    let y = y
        .iter()
        .enumerate()
        .map(|(k, y)| y + 1e-3 * (((k as f64 * 12.9898).sin() * 43758.5453).fract() - 0.5))
        .collect();
    IoData::new(u, y, 1e-3).expect("finite record")
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let data = match args.get(1) {
        Some(path) => {
            let dt = args.get(2).map_or(Ok(1e-3), |s| s.parse::<f64>())?;
            IoData::read_csv_file(path, dt)?
        }
        None => {
            let path = std::env::temp_dir().join("sysid_example.csv");
            generated_record().write_csv_file(&path)?;
            println!("wrote and read back {}", path.display());
            IoData::read_csv_file(&path, 1e-3)?
        }
    };
    // Hold out the last 30 % for the free-run validation.
    let (estimation, validation) = data.split(0.7)?;
    let options = SweepOptions {
        max_order: 8,
        ..Default::default()
    };
    let result = sweep(&estimation, Some(&validation), &options)?;
    print!("{result}");
    for rule in [
        OrderSelection::Paper,
        OrderSelection::MinValidation,
        OrderSelection::Aic,
    ] {
        let choice = select_order(&result, rule)?;
        println!("{rule}: {}", choice.reason);
    }
    let spectrum = amplitude_spectrum(&data.y, data.dt, true)?;
    if let Some((f, a)) = spectrum.peak(1e-9) {
        println!("output spectrum peak: {a:.3e} at {f:.2} Hz");
    }
    Ok(())
}
