//! The scene check's messages say what it accepts (issue 32, item 6).

use super::Scene;

fn refusal(text: &str) -> String {
    format!("{:#}", Scene::parse(text).unwrap_err())
}

#[test]
fn the_documented_bounds_of_light_toward_are_accepted() {
    // Its message promises 1e-6..=1e6; the f32 of 1e-6 is 9.99999997e-7 in f64.
    for text in [
        "[light]\ntoward = [1e-6, 0.0, 0.0]\n",
        "[light]\ntoward = [0.0, 0.0, 1e6]\n",
    ] {
        Scene::parse(text).unwrap_or_else(|e| panic!("{text:?}: {e:#}"));
    }
    let e = refusal("[light]\ntoward = [9e-7, 0.0, 0.0]\n");
    assert!(e.contains("light.toward") && e.contains("1e-6..=1e6"), "{e}");
}

#[test]
fn out_of_range_transforms_and_targets_name_their_key_and_value() {
    let e =
        refusal("[groom]\nsource = \"hair\"\nhair = \"g.hair\"\n[head]\nobj = \"h.obj\"\nscale = 1e300\n");
    assert!(
        e.contains("head.scale") && e.contains("1e300") && !e.contains("inf"),
        "{e}"
    );
    let e = refusal("[head]\nscale = 0.01\n");
    assert!(e.contains("head.scale") && e.contains("generated groom"), "{e}");
    let e = refusal("[camera]\ntarget_m = [0.0, 1e30, 0.0]\n");
    assert!(e.contains("camera.target_m") && e.contains("1000"), "{e}");
    Scene::parse("[camera]\ntarget_m = [0.0, 0.1, 0.0]\n").unwrap();
}

#[test]
fn a_huge_line_is_not_echoed_whole() {
    // A deeply nested array on one line: the parser refuses it and quotes the line.
    let depth = 50_000;
    let text = format!(
        "[camera]\ntarget_m = {}{}\n",
        "[".repeat(depth),
        "]".repeat(depth)
    );
    let e = refusal(&text);
    assert!(
        e.len() < 2_000,
        "{} bytes of error: {}",
        e.len(),
        &e[..400.min(e.len())]
    );
    assert!(e.contains("more bytes") || !e.contains("[[[["), "{e}");
}
