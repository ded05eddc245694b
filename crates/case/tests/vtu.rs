//! VTU/PVD files opened by an independent reader (meshio), when the venv
//! has it; the structural round trip is in the unit tests of `vtu.rs`.

use slosh_case::vtu::{write_points_vtu, write_pvd, VtuField};
use std::path::Path;

#[test]
fn meshio_reads_our_vtu() {
    let py = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../.venv/bin/python");
    let has_meshio = py.exists()
        && std::process::Command::new(&py)
            .args(["-c", "import meshio"])
            .status()
            .is_ok_and(|s| s.success());
    if !has_meshio {
        eprintln!("note: .venv with meshio not found, independent VTU check skipped");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("s.vtu");
    let n = 50;
    let pts: Vec<[f32; 3]> = (0..n).map(|i| [i as f32 * 0.1, 1.0, -(i as f32)]).collect();
    let vel: Vec<[f32; 3]> = (0..n).map(|i| [1.0, i as f32, 0.5]).collect();
    let rho: Vec<f32> = (0..n).map(|i| 999.0 + i as f32).collect();
    let grp: Vec<u32> = (0..n).map(|i| (i % 3) as u32).collect();
    write_points_vtu(
        &p,
        &pts,
        &[
            VtuField::Vector("velocity", &vel),
            VtuField::Scalar("density", &rho),
            VtuField::Int("group", &grp),
        ],
    )
    .unwrap();
    write_pvd(&dir.path().join("s.pvd"), &[(0.25, "s.vtu".into())]).unwrap();
    let script = r#"
import sys, meshio, numpy as np
import xml.etree.ElementTree as ET
m = meshio.read(sys.argv[1])
n = 50
i = np.arange(n)
assert m.points.shape == (n, 3), m.points.shape
assert np.array_equal(m.points[:, 0], (i * np.float32(0.1)).astype(np.float32)), m.points[:3]
assert np.array_equal(m.point_data['velocity'][:, 1], i)
assert np.array_equal(m.point_data['density'].ravel(), 999 + i)
assert m.point_data['group'].dtype == np.uint32 and np.array_equal(m.point_data['group'].ravel(), i % 3)
assert len(m.cells) == 1 and m.cells[0].type == 'vertex'
assert np.array_equal(m.cells[0].data.ravel(), i)
ds = ET.parse(sys.argv[2]).getroot().find('Collection').findall('DataSet')
assert [(d.get('timestep'), d.get('file')) for d in ds] == [('0.25', 's.vtu')]
print('ok')
"#;
    let out = std::process::Command::new(&py)
        .arg("-c")
        .arg(script)
        .arg(&p)
        .arg(dir.path().join("s.pvd"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}
