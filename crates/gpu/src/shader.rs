//! Shader sources: the shared WGSL modules, the bindings of a pass
//! generated from the buffers its plan entry declares, and a small
//! preprocessor for the switches.
//!
//! A pass's WGSL sees exactly its declared buffers: the composer writes one
//! `var<storage>` per buffer (read-only for inputs, read-write for outputs)
//! and typed accessors (`position_at(i)`, `acceleration_set(i, v)`), so a
//! pass that reads an undeclared buffer does not compile. Switches are
//! defines (`#if SHIFTING` ... `#else` ... `#endif`): a scene without
//! shifting compiles no shifting code and binds no shifting buffer. WGSL's
//! override constants cannot do that, since an identifier must exist even
//! in a branch that is never taken. The preprocessor is hand-written
//! (thirty lines) because the crates that offer one (naga_oil) pin other
//! naga versions than wgpu 30's.

use crate::GpuError;
use slosh_solver::plan::Buffer;

/// The shared helpers: kernel, small-matrix maths, the grid's neighbour
/// ranges and the environment uniform.
pub const COMMON: &str = include_str!("wgsl/common.wgsl");

/// The define under which `#fluid_neighbours` reads the neighbour list
/// (an extra binding `neighbour_list`: the counts, then the indices).
pub const NEIGHBOUR_LIST: &str = "NEIGHBOUR_LIST";

/// Element type of a bound array.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Elem {
    /// `array<f32>`.
    F32,
    /// `array<u32>`.
    U32,
    /// `array<atomic<u32>>`: an extra array (not a plan buffer) that a
    /// pass reduces into (counters, maxima of non-negative float bits).
    Atomic,
}

/// One storage binding of a pass.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Binding {
    /// WGSL name.
    pub name: String,
    /// Element type.
    pub elem: Elem,
    /// Components per item (accessors are generated for 3, 6 and 15).
    pub comps: u32,
    /// Written by the pass.
    pub write: bool,
}

/// WGSL name of a buffer (its snake-case plan name).
pub fn wgsl_name(b: Buffer) -> String {
    let dbg = format!("{b:?}");
    let mut s = String::new();
    for (k, ch) in dbg.chars().enumerate() {
        if ch.is_uppercase() && k > 0 {
            s.push('_');
        }
        s.push(ch.to_ascii_lowercase());
    }
    s
}

/// The GPU arrays behind one plan buffer: `Cells` and `Elements` are two
/// arrays each (the items and the cell starts).
pub fn arrays_of(b: Buffer) -> Vec<(String, Elem, u32)> {
    use Buffer as B;
    match b {
        B::Cells => vec![
            ("cell".into(), Elem::U32, 1),
            ("cell_start".into(), Elem::U32, 1),
        ],
        B::Elements => vec![
            ("elements".into(), Elem::F32, crate::buffers::ELEMENT_WORDS),
            ("element_start".into(), Elem::U32, 1),
        ],
        B::Id | B::FreeSurface | B::NeighbourCount => vec![(wgsl_name(b), Elem::U32, 1)],
        // One f32 on the device (the host's f64 is 2 words).
        B::StepSize => vec![(wgsl_name(b), Elem::F32, 1)],
        _ => vec![(wgsl_name(b), Elem::F32, b.components() as u32)],
    }
}

/// The bindings of a pass that reads `inputs` and writes `outputs`, in
/// binding order (after the two uniforms).
pub fn bindings(inputs: &[Buffer], outputs: &[Buffer]) -> Vec<Binding> {
    let mut all: Vec<Buffer> = inputs.iter().chain(outputs).copied().collect();
    all.sort_by_key(|b| *b as u32);
    all.dedup();
    let mut v = Vec::new();
    for b in all {
        let write = outputs.contains(&b);
        for (name, elem, comps) in arrays_of(b) {
            v.push(Binding {
                name,
                elem,
                comps,
                write,
            });
        }
    }
    v
}

/// WGSL declarations and accessors of the bindings.
pub fn declarations(bindings: &[Binding], consts: &str) -> String {
    let mut s = String::new();
    s.push_str("@group(0) @binding(0) var<uniform> env: Env;\n");
    s.push_str(consts);
    s.push_str("\n@group(0) @binding(1) var<uniform> c: Consts;\n");
    for (k, b) in bindings.iter().enumerate() {
        let access = if b.write { "read_write" } else { "read" };
        let ty = match b.elem {
            Elem::F32 => "f32",
            Elem::U32 => "u32",
            Elem::Atomic => "atomic<u32>",
        };
        s.push_str(&format!(
            "@group(0) @binding({}) var<storage, {access}> {}: array<{ty}>;\n",
            k + 2,
            b.name
        ));
        let n = &b.name;
        match (b.elem, b.comps) {
            (Elem::F32, 3) => {
                s.push_str(&format!(
                    "fn {n}_at(i: u32) -> vec3<f32> {{ let b = 3u * i; return vec3<f32>({n}[b], {n}[b + 1u], {n}[b + 2u]); }}\n"
                ));
                if b.write {
                    s.push_str(&format!(
                        "fn {n}_set(i: u32, v: vec3<f32>) {{ let b = 3u * i; {n}[b] = v.x; {n}[b + 1u] = v.y; {n}[b + 2u] = v.z; }}\n"
                    ));
                }
            }
            (Elem::F32, m) if m == 6 || m == 15 => {
                s.push_str(&format!(
                    "fn {n}_at(i: u32) -> array<f32, {m}> {{ var a: array<f32, {m}>; for (var k = 0u; k < {m}u; k++) {{ a[k] = {n}[{m}u * i + k]; }} return a; }}\n"
                ));
                if b.write {
                    s.push_str(&format!(
                        "fn {n}_set(i: u32, a: array<f32, {m}>) {{ for (var k = 0u; k < {m}u; k++) {{ {n}[{m}u * i + k] = a[k]; }} }}\n"
                    ));
                }
            }
            _ => {}
        }
    }
    s
}

/// Keep the lines of `src` whose `#if NAME` / `#else` / `#endif` blocks are
/// on for `defines` (nested blocks allowed; `#if !NAME` negates).
pub fn preprocess(src: &str, defines: &[&str], file: &str) -> Result<String, GpuError> {
    let mut out = String::with_capacity(src.len());
    // Each level: (this block's condition, all enclosing blocks on).
    let mut stack: Vec<(bool, bool)> = Vec::new();
    let on = |st: &[(bool, bool)]| st.last().is_none_or(|&(c, outer)| c && outer);
    for (k, line) in src.lines().enumerate() {
        let t = line.trim_start();
        let err = |m: &str| GpuError::Shader(format!("{file}:{}: {m}", k + 1));
        if let Some(rest) = t.strip_prefix("#if ") {
            let name = rest.trim();
            let (neg, name) = match name.strip_prefix('!') {
                Some(n) => (true, n.trim()),
                None => (false, name),
            };
            let outer = on(&stack);
            stack.push((defines.contains(&name) != neg, outer));
        } else if t.starts_with("#else") {
            let top = stack.last_mut().ok_or_else(|| err("#else without #if"))?;
            top.0 = !top.0;
        } else if t.starts_with("#endif") {
            stack.pop().ok_or_else(|| err("#endif without #if"))?;
        } else if on(&stack) {
            match neighbour_loop(t, defines.contains(&NEIGHBOUR_LIST)) {
                Some(Ok(code)) => out.push_str(&code),
                Some(Err(m)) => return Err(err(&m)),
                None => out.push_str(line),
            }
            out.push('\n');
        } else {
            // Keep line numbers: a blank line for each dropped one.
            out.push('\n');
        }
    }
    if !stack.is_empty() {
        return Err(GpuError::Shader(format!("{file}: #if without #endif")));
    }
    Ok(out)
}

/// The neighbour loops every pass runs, written once (they mirror
/// `slosh_solver::passes::{for_fluid_neighbours, for_fluid_near,
/// for_wall_neighbours}` and run the CPU's order), as one-line directives
/// whose body ends at `#end_neighbours`:
///
/// - `#fluid_neighbours(i, xi)`: every fluid particle `j != i` within the
///   support of particle `i` at `xi`, with `r = r_j - xi` and `r2 = |r|^2`;
/// - `#fluid_near(cell, x)`: every fluid particle `j` within the support of
///   the point `x` in grid cell `cell`, with `r = x - r_j`;
/// - `#wall_neighbours(cell, x)`: every element `b` within the support of
///   `x` in cell `cell`, with `r = r_b - x`;
/// - `#entry(i, count)`: the pass's entry point, one invocation per item
///   `i < count` (its body ends with the function's `}`);
/// - `#entry_group(i, count)`: the same for a pass that sums over its
///   workgroup (`PARTIALS` in `wgsl/common.wgsl`): no invocation returns
///   early; `in_range` is `i < count`.
///
/// With `list` (the [`NEIGHBOUR_LIST`] define), `#fluid_neighbours` walks
/// the step's neighbour list instead of the cells: the same `j`, in the
/// same order, without testing the candidates again (see
/// `passes/neighbours.rs`).
fn neighbour_loop(t: &str, list: bool) -> Option<Result<String, String>> {
    let args = |name: &str| -> Option<Result<(String, String), String>> {
        let rest = t.strip_prefix(name)?.trim();
        let inner = rest.strip_prefix('(').and_then(|r| r.strip_suffix(')'));
        Some(match inner.and_then(|a| a.split_once(',')) {
            Some((a, b)) => Ok((a.trim().to_string(), b.trim().to_string())),
            None => Err(format!("{name} takes two arguments: {name}(a, b)")),
        })
    };
    let r2 = "let r2 = r.x * r.x + r.y * r.y + r.z * r.z;";
    if let Some(a) = args("#entry_group") {
        // The entry point of a pass that sums over its workgroup: every
        // invocation runs (barriers need them all), `in_range` says whether
        // it has an item, `li` and `wg` are its index in the workgroup and
        // the workgroup's.
        let w = crate::pipeline::WORKGROUP;
        return Some(a.map(|(i, count)| {
            format!(
                "@compute @workgroup_size({w}) fn main(@builtin(global_invocation_id) gid: vec3<u32>, \
                 @builtin(local_invocation_index) li: u32, @builtin(workgroup_id) wid: vec3<u32>, \
                 @builtin(num_workgroups) nw: vec3<u32>) {{ let {i} = gid.x + gid.y * nw.x * {w}u; \
                 let wg = wid.x + wid.y * nw.x; let in_range = {i} < {count};"
            )
        }));
    }
    if let Some(a) = args("#entry") {
        // The entry point over items 0..count, one invocation each, on a
        // grid of up to two dimensions of workgroups.
        let w = crate::pipeline::WORKGROUP;
        return Some(a.map(|(i, count)| {
            format!(
                "@compute @workgroup_size({w}) fn main(@builtin(global_invocation_id) gid: vec3<u32>, \
                 @builtin(num_workgroups) nw: vec3<u32>) {{ let {i} = gid.x + gid.y * nw.x * {w}u; \
                 if ({i} >= {count}) {{ return; }}"
            )
        }));
    }
    if t.starts_with("#end_neighbours") {
        return Some(Ok("} } }".into()));
    }
    if let Some(a) = args("#fluid_neighbours") {
        if list {
            return Some(a.map(|(i, xi)| {
                format!(
                    "let nbc = min(neighbour_list[{i}], env.list_cap); \
                     for (var nbq = 0u; nbq < nbc; nbq++) {{ let j = neighbour_list[env.n + {i} * env.list_stride_i + nbq * env.list_stride_k]; \
                     {{ let r = position_at(j) - {xi}; {r2} {{"
                )
            }));
        }
        return Some(a.map(|(i, xi)| {
            format!(
                "for (var nbk = 0u; nbk < 9u; nbk++) {{ let nbr = fluid_range(cell[{i}], nbk); \
                 for (var j = nbr.x; j < nbr.y; j++) {{ let r = position_at(j) - {xi}; {r2} \
                 if (r2 < env.support2 && j != {i}) {{"
            )
        }));
    }
    if let Some(a) = args("#fluid_near") {
        return Some(a.map(|(c, x)| {
            format!(
                "for (var nbk = 0u; nbk < 9u; nbk++) {{ let nbr = fluid_range({c}, nbk); \
                 for (var j = nbr.x; j < nbr.y; j++) {{ let r = {x} - position_at(j); {r2} \
                 if (r2 < env.support2) {{"
            )
        }));
    }
    if let Some(a) = args("#wall_neighbours") {
        return Some(a.map(|(c, x)| {
            format!(
                "for (var nbk = 0u; nbk < 9u; nbk++) {{ let nbr = element_range({c}, nbk); \
                 for (var b = nbr.x; b < nbr.y; b++) {{ let r = element_centroid(b) - {x}; {r2} \
                 if (r2 < env.support2) {{"
            )
        }));
    }
    None
}

/// The whole source of a pass: the shared module, the bindings and the
/// pass's own module, preprocessed for `defines`.
pub fn compose(
    pass: &str,
    file: &str,
    consts: &str,
    bindings: &[Binding],
    defines: &[&str],
) -> Result<String, GpuError> {
    let common = preprocess(COMMON, defines, "wgsl/common.wgsl")?;
    let body = preprocess(pass, defines, file)?;
    Ok(format!(
        "{common}\n// ---- bindings\n{}\n// ---- {file}\n{body}",
        declarations(bindings, consts)
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn preprocessor_keeps_the_switched_on_lines() {
        let src = "a\n#if X\nb\n#if !Y\nc\n#else\nd\n#endif\n#else\ne\n#endif\nf\n";
        let on = preprocess(src, &["X"], "t").unwrap();
        let kept: Vec<&str> = on.lines().filter(|l| !l.is_empty()).collect();
        assert_eq!(kept, ["a", "b", "c", "f"]);
        let off = preprocess(src, &["Y"], "t").unwrap();
        let kept: Vec<&str> = off.lines().filter(|l| !l.is_empty()).collect();
        assert_eq!(kept, ["a", "e", "f"]);
        assert!(preprocess("#if X\n", &[], "t").is_err());
        assert!(preprocess("#endif\n", &[], "t")
            .unwrap_err()
            .to_string()
            .contains("t:1"));
    }

    #[test]
    fn names_follow_the_plan() {
        assert_eq!(wgsl_name(Buffer::WallGradient), "wall_gradient");
        assert_eq!(wgsl_name(Buffer::Position), "position");
        let b = bindings(
            &[Buffer::Position, Buffer::Cells],
            &[Buffer::Renormalisation],
        );
        let names: Vec<&str> = b.iter().map(|x| x.name.as_str()).collect();
        assert_eq!(names, ["position", "cell", "cell_start", "renormalisation"]);
        assert!(b[3].write && !b[0].write);
    }
}
