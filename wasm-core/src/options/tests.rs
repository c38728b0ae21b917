//! Tests of `options`, and the TypeScript generated from it.

use super::*;

#[test]
fn the_paper_is_every_change_off_and_best_every_change_on() {
    assert_eq!(PipelineOptions::best().without(&Refinement::ALL), PipelineOptions::paper());
    for r in Refinement::ALL {
        assert!(r.is_on(&PipelineOptions::best()), "{r:?} is off in best()");
        assert!(!r.is_on(&PipelineOptions::paper()), "{r:?} is on in paper()");
        assert_eq!(Refinement::from_name(&r.name()), Some(r));
    }
}

#[test]
fn each_change_switches_off_alone_except_the_levels_built_on_it() {
    let best = PipelineOptions::best();
    for r in Refinement::ALL {
        let o = best.without(&[r]);
        let off: Vec<Refinement> = Refinement::ALL.into_iter().filter(|x| !x.is_on(&o)).collect();
        let expected = match r {
            Refinement::ShadingRays => vec![Refinement::ShadingRays, Refinement::DeepShadows],
            Refinement::ConnectedCandidates => vec![Refinement::ConnectedCandidates, Refinement::ConnectedTurns],
            Refinement::LocalFit => vec![Refinement::LocalFit, Refinement::LocalFitSpan],
            Refinement::RunCandidates => {
                vec![Refinement::RunCandidates, Refinement::RibbonAxes, Refinement::RibbonLanes]
            }
            Refinement::RibbonAxes => vec![Refinement::RibbonAxes, Refinement::RibbonLanes],
            Refinement::LineAssignment => {
                vec![Refinement::LineAssignment, Refinement::AssignmentForward, Refinement::AssignmentGlobal]
            }
            Refinement::AssignmentForward => vec![Refinement::AssignmentForward, Refinement::AssignmentGlobal],
            _ => vec![r],
        };
        assert_eq!(off, expected, "without {r:?}");
    }
}

#[test]
fn options_read_back_as_written_and_unknown_fields_are_refused() {
    let json = serde_json::to_string(&PipelineOptions::best()).unwrap();
    assert_eq!(serde_json::from_str::<PipelineOptions>(&json).unwrap(), PipelineOptions::best());
    let typo = json.replace("\"mixed_pixels\"", "\"mixed_pixel\"");
    let err = serde_json::from_str::<PipelineOptions>(&typo).unwrap_err().to_string();
    assert!(err.contains("mixed_pixel"), "{err}");
    let level = json.replace("rays_deeper_rivals", "deeper");
    assert!(serde_json::from_str::<PipelineOptions>(&level).is_err());
}

/// The TypeScript the front end imports. `DLO_WRITE_TS=1` rewrites it (`npm run gen:options`).
fn typescript() -> String {
    let decls = [
        PreprocessingOptions::decl(),
        Shading::decl(),
        SegmentationOptions::decl(),
        Connectivity::decl(),
        TravelDirection::decl(),
        Candidates::decl(),
        LineAssignment::decl(),
        PropagationOptions::decl(),
        LineChoiceOptions::decl(),
        LocalFit::decl(),
        OutputCurveOptions::decl(),
        CritiqueReturns::decl(),
        CritiqueOptions::decl(),
        SecondOpinionOptions::decl(),
        VerdictOptions::decl(),
        PipelineOptions::decl(),
        Refinement::decl(),
        crate::params::Params::decl(),
        crate::params::CannySettings::decl(),
    ];
    let json = |o: &PipelineOptions| serde_json::to_string_pretty(o).unwrap();
    let names: Vec<String> = Refinement::ALL.iter().map(|r| format!("'{}'", r.name())).collect();
    let mut out = String::from(
        "// Generated from wasm-core/src/options.rs by `npm run gen:options`; do not edit.\n\
         // The core's tests fail when this file differs from what they generate.\n\n",
    );
    for d in decls {
        out += &format!("export {d}\n\n");
    }
    out += &format!("/** Every change on: the best measured pipeline, the default. */\nexport const BEST_PIPELINE: PipelineOptions = {};\n\n", json(&PipelineOptions::best()));
    out += &format!(
        "/** The paper's method: every change off. */\nexport const PAPER_PIPELINE: PipelineOptions = {};\n\n",
        json(&PipelineOptions::paper())
    );
    out += &format!(
        "/** The changes by name, for `--without`. */\nexport const REFINEMENTS: readonly Refinement[] = [{}];\n\n",
        names.join(", ")
    );
    use crate::params::*;
    out += &format!(
        "/** Table 3's parameters before the critique retunes them, windows scaled to px/D (`params::Params::initial`). */\n\
         export function initialParams(pxPerD: number): Params {{\n  return {{ thr1: {INITIAL_THR1:?}, thr2: {INITIAL_THR2:?}, thr3: {INITIAL_THR3:?}, ws_depth: {WS_DEPTH_D:?} * pxPerD, ws_half_height: {WS_HALF_HEIGHT_D:?} * pxPerD, mpc_max: {INITIAL_MPC_MAX}, mp_max: {INITIAL_MP_MAX} }};\n}}\n\n"
    );
    out += &format!(
        "/** Canny thresholds (`params::DEFAULT_CANNY`). */\nexport const DEFAULT_CANNY: CannySettings = {};\n",
        serde_json::to_string(&DEFAULT_CANNY).unwrap()
    );
    out
}

#[test]
fn the_generated_initial_parameters_are_the_cores() {
    // The TypeScript function is written from the constants; check it means the same.
    let ts = typescript();
    let p = crate::params::Params::initial(4.0);
    assert!(ts.contains("thr1: 60.0,") && ts.contains("ws_depth: 2.0 * pxPerD"), "{ts}");
    assert_eq!((p.ws_depth, p.ws_half_height), (8.0, 6.0));
}

#[test]
fn the_generated_typescript_is_current() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../web/src/engine/pipeline-options.generated.ts");
    let fresh = typescript();
    if std::env::var_os("DLO_WRITE_TS").is_some() {
        std::fs::write(path, &fresh).unwrap();
    }
    let on_disk = std::fs::read_to_string(path).unwrap_or_default();
    assert!(on_disk == fresh, "{path} is stale: run `npm run gen:options`");
}
