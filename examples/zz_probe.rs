use lamfin::integrate::Simulator;
use lamfin::model::vec2::{dot, unit};
use lamfin::model::Params;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let ei: f64 = args.get(1).map(|s| s.parse().unwrap()).unwrap_or(3.14);
    let amp: f64 = args.get(2).map(|s| s.parse().unwrap()).unwrap_or(0.04);
    let p = Params::with_ei_gfcm2(ei);
    let mut sim = Simulator::new(p.clone(), 1).unwrap();
    let f = sim.model().film.clone();
    let mut counts = std::collections::BTreeMap::new();
    let mut maxd = std::collections::BTreeMap::new();
    let mut maxr = std::collections::BTreeMap::new();
    let (mut thmin, mut thmax) = (10.0f64, -10.0f64);
    for k in 0..3000 {
        let t = k as f64 * 1e-3;
        sim.set_time(t);
        let tau = amp * (4.0 * std::f64::consts::PI * t).cos() + if t >= 1.0 { 0.003 } else { 0.0 };
        sim.set_input(tau);
        let th = sim.state()[0];
        thmin = thmin.min(th);
        thmax = thmax.max(th);
        let ws = match sim.evaluate() {
            Ok(w) => w,
            Err(e) => {
                println!("t={t}: {e}");
                break;
            }
        };
        let e = unit(th);
        for j in 0..f.joints() {
            let c = ws.contacts[j];
            if c.depth <= 0.0 {
                continue;
            }
            let pj = ws.kin.joint(&f, j);
            let s = dot(pj, e);
            let sigma = if f.is_right(j) { -1.0 } else { 1.0 };
            let v = sigma * dot(pj, [-e[1], e[0]]);
            let reg = if s > p.fin_length {
                if v >= 0.0 {
                    "tip-own"
                } else {
                    "tip-far"
                }
            } else if s < 0.0 {
                if v >= 0.0 {
                    "piv-own"
                } else {
                    "piv-far"
                }
            } else {
                if v >= 0.0 {
                    "plate"
                } else {
                    "plate-past"
                }
            };
            *counts.entry((reg, j)).or_insert(0) += 1;
            if reg == "tip-far" || reg == "piv-far" {
                let u = if s > p.fin_length {
                    s - p.fin_length
                } else {
                    -s
                };
                let r = u.hypot(v);
                let m = maxr.entry(j).or_insert((0.0f64, 0.0f64, 0.0f64));
                if r > m.0 {
                    *m = (r, v.atan2(u).to_degrees(), c.depth);
                }
            }
            let m = maxd.entry(reg).or_insert((0.0f64, 0.0f64));
            m.0 = m.0.max(c.depth);
            m.1 = m.1.max(ws.contact_force[j]);
        }
        if let Err(e) = sim.advance(1e-3) {
            println!("t={t}: {e}");
            break;
        }
    }
    println!(
        "theta range {:.2} .. {:.2} deg",
        (thmin - 1.5707963).to_degrees(),
        (thmax - 1.5707963).to_degrees()
    );
    for ((r, j), c) in &counts {
        println!("{r} joint {j}: {c}");
    }
    println!("max (D, |F|) per region: {maxd:?}");
    println!("far-cap contacts, largest r per joint (r m, a deg, D m): {maxr:?}");
}
