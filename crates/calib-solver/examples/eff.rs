use calib_solver::*;
use platform_model::*;
fn main() {
    let truth = builtin("nategh-agheli-2009-measured").unwrap();
    let nominal = builtin("nategh-agheli-2009").unwrap();
    let ftol: f64 = std::env::args().nth(1).map(|s| s.parse().unwrap()).unwrap_or(1e-10);
    let trials = 400;
    let mut opts = CalibrationOptions::default();
    opts.stage3.ftol = ftol;
    let ang = [-60.0, -25.0, 30.0, 65.0];
    let crb = cramer_rao(&truth, &paper_protocol(&ang, Noise::None, 0), 0.001/3f64.sqrt()).unwrap();
    let (mut sb, mut sp) = (0.0, 0.0);
    for s in 0..trials {
        let o = trial(&truth, &nominal, &paper_protocol(&ang, Noise::Uniform{amplitude:0.001}, 1000+s), &opts);
        sb += o.rms_base_error.powi(2); sp += o.rms_platform_error.powi(2);
    }
    let n = trials as f64;
    println!("ftol {ftol:e}: base {:.4} / crb {:.4} = {:.3}; plat {:.4}/{:.4} = {:.3}", (sb/n).sqrt(), crb.rms_base(), (sb/n).sqrt()/crb.rms_base(), (sp/n).sqrt(), crb.rms_platform(), (sp/n).sqrt()/crb.rms_platform());
    // gaussian
    let (mut sb, mut sp) = (0.0, 0.0);
    for s in 0..trials {
        let o = trial(&truth, &nominal, &paper_protocol(&ang, Noise::Gaussian{sigma:0.001/3f64.sqrt()}, 1000+s), &opts);
        sb += o.rms_base_error.powi(2); sp += o.rms_platform_error.powi(2);
    }
    println!("gaussian: base ratio {:.3} plat ratio {:.3}", (sb/n).sqrt()/crb.rms_base(), (sp/n).sqrt()/crb.rms_platform());
}
