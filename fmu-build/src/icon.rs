//! `model.png`, the FMU's icon: the fin and the film at rest, drawn from the physics (the
//! initial state of [`Model`], the film's joints placed by [`film_kinematics`]) and rasterised
//! here with 4x4 supersampling, encoded by the `png` crate.
//!
//! Top view, +y up: the body's base bar between the fixed joints R1 and L1, the fluid the film
//! encloses (light blue), the film as the polyline of its joints (dark blue, joints as dots), the
//! fin as a 2h-thick plate from the pivot (black) with its round tip cap (orange).

use lamfin::model::film::{film_kinematics, Kinematics};
use lamfin::model::vec2::V2;
use lamfin::model::{Model, Params, State};

/// Width and height of the icon [px].
pub const SIZE: u32 = 256;
const SUB: usize = 4;

type Rgb = [f64; 3];
const BACKGROUND: Rgb = [255.0, 255.0, 255.0];
const FLUID: Rgb = [200.0, 226.0, 248.0];
const BODY: Rgb = [150.0, 150.0, 150.0];
const FILM: Rgb = [20.0, 60.0, 140.0];
const FIN: Rgb = [225.0, 120.0, 30.0];
const PIVOT: Rgb = [0.0, 0.0, 0.0];

/// Distance from p to the segment a-b.
fn segment_distance(p: V2, a: V2, b: V2) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = dx * dx + dy * dy;
    let s = if len2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p[0] - a[0] - s * dx).hypot(p[1] - a[1] - s * dy)
}

/// Even-odd rule.
fn inside_polygon(p: V2, poly: &[V2]) -> bool {
    let mut inside = false;
    let mut j = poly.len() - 1;
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[j]);
        if (a[1] > p[1]) != (b[1] > p[1])
            && p[0] < (b[0] - a[0]) * (p[1] - a[1]) / (b[1] - a[1]) + a[0]
        {
            inside = !inside;
        }
        j = i;
    }
    inside
}

/// The film outline at rest: R1 .. R(n+1) (the apex), then Ln .. L1 [m].
pub fn film_outline(refine: usize) -> Result<(Model, Vec<V2>), String> {
    let model = Model::new(Params::default(), refine).map_err(|e| e.to_string())?;
    let state = State::initial(&model);
    let f = &model.film;
    let mut kin = Kinematics::new(f);
    film_kinematics(f, State::view(&state.y).film(), &mut kin);
    let mut outline: Vec<V2> = kin.right[..=f.n].to_vec();
    outline.extend(kin.left[..f.n].iter().rev());
    Ok((model, outline))
}

/// The icon as PNG bytes, for film refinement `refine`.
pub fn model_png(refine: usize) -> Result<Vec<u8>, String> {
    let (model, outline) = film_outline(refine)?;
    let p = &model.params;
    let theta = p.theta_start;
    let tip = [p.fin_length * theta.cos(), p.fin_length * theta.sin()];
    let h = p.fin_half_thickness;

    // World to pixels: the drawing's bounding box, uniformly scaled into the square.
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for q in outline.iter().chain([&[0.0, 0.0], &tip]) {
        for k in 0..2 {
            lo[k] = lo[k].min(q[k]);
            hi[k] = hi[k].max(q[k]);
        }
    }
    let span = (hi[0] - lo[0]).max(hi[1] - lo[1]);
    let px = span * 1.12 / SIZE as f64; // metres per pixel, 6 % margin each side
    let centre = [(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0];
    let world = |x: f64, y: f64| -> V2 {
        let half = SIZE as f64 / 2.0;
        [centre[0] + (x - half) * px, centre[1] - (y - half) * px]
    };

    let film_half_width = 1.1 * px;
    let joint_radius = 1.9 * px;
    let body_half_height = 2.0 * px;
    let pivot_radius = 3.5 * px;
    let a = p.base_half_width;
    let colour_at = |q: V2| -> Rgb {
        if q[0].hypot(q[1]) <= pivot_radius {
            return PIVOT;
        }
        if segment_distance(q, [0.0, 0.0], tip) <= h {
            return FIN;
        }
        if outline
            .iter()
            .any(|&j| (q[0] - j[0]).hypot(q[1] - j[1]) <= joint_radius)
        {
            return FILM;
        }
        if outline
            .windows(2)
            .any(|w| segment_distance(q, w[0], w[1]) <= film_half_width)
        {
            return FILM;
        }
        if q[0].abs() <= 1.6 * a && q[1].abs() <= body_half_height {
            return BODY;
        }
        if inside_polygon(q, &outline) {
            return FLUID;
        }
        BACKGROUND
    };

    let mut pixels = Vec::with_capacity((SIZE * SIZE * 3) as usize);
    for row in 0..SIZE {
        for col in 0..SIZE {
            let mut sum = [0.0; 3];
            for si in 0..SUB {
                for sj in 0..SUB {
                    let x = col as f64 + (sj as f64 + 0.5) / SUB as f64;
                    let y = row as f64 + (si as f64 + 0.5) / SUB as f64;
                    let c = colour_at(world(x, y));
                    for k in 0..3 {
                        sum[k] += c[k];
                    }
                }
            }
            for s in sum {
                pixels.push((s / (SUB * SUB) as f64).round() as u8);
            }
        }
    }

    let mut bytes = Vec::new();
    let mut enc = png::Encoder::new(&mut bytes, SIZE, SIZE);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    let mut w = enc.write_header().map_err(|e| format!("model.png: {e}"))?;
    w.write_image_data(&pixels)
        .map_err(|e| format!("model.png: {e}"))?;
    w.finish().map_err(|e| format!("model.png: {e}"))?;
    Ok(bytes)
}
