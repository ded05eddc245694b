//! Torispherical heads are described twice: by the scene schema
//! (`slosh-case`, which does not depend on the geometry) and by the
//! geometry (`slosh_geom::Heads`). The two must accept and reject the same
//! crown and knuckle radii (blaming the same field), fill in the same
//! defaults, and give the same head depth and bounds.

use slosh_case::scene::{Axis, Heads, Tank};
use slosh_case::{Scene, SceneError};
use slosh_geom::{GeomError, Shape};
use slosh_seed::analytic_tank;

/// The default scene with torispherical heads of the given radii (`None`:
/// the default) on a cylinder of radius `r`.
fn scene(r: f64, crown: Option<f64>, knuckle: Option<f64>) -> Scene {
    let mut s = Scene::default_scene();
    s.tank = Tank::Cylinder {
        radius: r,
        length: 4.0 * r,
        axis: Axis::X,
        heads: Heads::Torispherical,
        crown_radius: crown,
        knuckle_radius: knuckle,
        baffles: Vec::new(),
    };
    s
}

/// The field the scene checks blame, `Ok` when they accept.
fn case_verdict(s: &Scene) -> Result<(), String> {
    match s.validate() {
        Ok(()) => Ok(()),
        Err(SceneError::Invalid { field, .. }) => Err(field),
        Err(e) => panic!("unexpected scene error {e}"),
    }
}

/// The field the geometry blames (as the scene names it), `Ok` when it
/// accepts.
fn geom_verdict(shape: &Shape) -> Result<(), String> {
    match shape.validate() {
        Ok(()) => Ok(()),
        Err(GeomError::InvalidParameter { name, .. }) => Err(match name.as_str() {
            "heads.crown" => "tank.crown_radius".to_string(),
            "heads.knuckle" => "tank.knuckle_radius".to_string(),
            other => format!("tank.{other}"),
        }),
        Err(e) => panic!("unexpected geometry error {e}"),
    }
}

#[test]
fn scene_and_geometry_accept_the_same_heads() {
    let mut accepted = 0;
    let mut rejected = 0;
    for r in [0.175, 1.0, 3.0] {
        let crowns = [
            None,
            Some(-r),
            Some(0.0),
            Some(0.5 * r),
            Some(r),
            Some(1.5 * r),
            Some(2.0 * r),
            Some(10.0 * r),
            Some(f64::NAN),
        ];
        let knuckles = [
            None,
            Some(-0.1 * r),
            Some(0.0),
            Some(1e-3 * r),
            Some(0.2 * r),
            Some(0.999 * r),
            Some(r),
            Some(1.2 * r),
            Some(3.0 * r),
            Some(f64::INFINITY),
        ];
        for crown in crowns {
            for knuckle in knuckles {
                let s = scene(r, crown, knuckle);
                let shape = analytic_tank(&s.tank).unwrap().shape;
                let (c, g) = (case_verdict(&s), geom_verdict(&shape));
                assert_eq!(c, g, "R {r}, crown {crown:?}, knuckle {knuckle:?}");
                if c.is_err() {
                    rejected += 1;
                    continue;
                }
                accepted += 1;
                // The same defaults: the same radii reach the geometry.
                let Shape::Cylinder { heads, .. } = shape else {
                    unreachable!("a cylinder scene gives a cylinder")
                };
                let slosh_geom::Heads::Torispherical {
                    crown: rc,
                    knuckle: rk,
                } = heads
                else {
                    panic!("{heads:?}")
                };
                assert_eq!(rc, crown.unwrap_or(2.0 * r));
                assert_eq!(rk, knuckle.unwrap_or(0.2 * r));
                // The same depth and bounds, to the bit.
                assert_eq!(s.tank.head_depth(), Some(heads.depth(r)));
                let (lo, hi) = s.tank.analytic_bounds().unwrap();
                let bb = shape.bbox();
                assert_eq!((lo, hi), (bb.min, bb.max));
            }
        }
    }
    assert!(
        accepted > 20 && rejected > 100,
        "{accepted} accepted, {rejected} rejected"
    );
}

#[test]
fn knuckle_equal_to_the_radius_is_refused_by_both() {
    let s = scene(1.0, Some(2.0), Some(1.0));
    let shape = analytic_tank(&s.tank).unwrap().shape;
    let want = Err("tank.knuckle_radius".to_string());
    assert_eq!(case_verdict(&s), want);
    assert_eq!(geom_verdict(&shape), want);
    // A crown equal to the radius (a hemispherical crown) is accepted.
    let s = scene(1.0, Some(1.0), Some(0.2));
    assert_eq!(case_verdict(&s), Ok(()));
    assert_eq!(geom_verdict(&analytic_tank(&s.tank).unwrap().shape), Ok(()));
}

#[test]
fn defaults_are_the_geometry_defaults() {
    let s = scene(0.5, None, None);
    let Some(geom) = analytic_tank(&s.tank) else {
        panic!("an analytic tank")
    };
    let Shape::Cylinder { heads, .. } = geom.shape else {
        panic!("a cylinder")
    };
    assert_eq!(heads, slosh_geom::Heads::torispherical_default(0.5));
    assert_eq!(
        slosh_geom::Heads::torispherical_radii(0.5, None, None),
        (1.0, 0.1)
    );
}
