//! `reaction_requests` refuses unknown joints, bodies and frames and badly sized lists with a
//! typed `ReactionRequestError` whose message names the model, the joint and what it knows.

use sinew_analyses::joint_reaction_analysis::{reaction_requests, ReactionRequestError};
use sinew_model::io::osim::{load_osim_with, LoadOptions};

fn strings(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

#[test]
fn reaction_request_errors_name_the_joint_and_the_frame() {
    let path = sinew_model::reference::opensim_reference().join("arm26/arm26.osim");
    let model = load_osim_with(&path, &LoadOptions { muscle_type: Some("Thelen2003Muscle_Deprecated".into()) }).unwrap();
    let e = reaction_requests(&model, &strings(&["r_elbow", "nope"]), &[], &[]).unwrap_err();
    assert!(matches!(&e, ReactionRequestError::UnknownJoint { joint, .. } if joint == "nope"), "{e:?}");
    let m = e.to_string();
    assert!(m.starts_with(&format!("model '{}' has no joint 'nope' (joints: ", model.name)) && m.contains("r_elbow"), "{m}");

    let e = reaction_requests(&model, &strings(&["r_elbow"]), &strings(&["middle"]), &[]).unwrap_err();
    assert_eq!(e.to_string(), "apply_on_bodies must be 'child' or 'parent', not 'middle'");

    let e = reaction_requests(&model, &strings(&["r_elbow", "r_shoulder"]), &[], &strings(&["ground", "child", "parent"])).unwrap_err();
    assert_eq!(e.to_string(), "express_in_frame has 3 entries; it must have 1 or one per joint (2)");

    let e = reaction_requests(&model, &strings(&["r_elbow"]), &[], &strings(&[" moon "])).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!("express_in_frame 'moon' for joint 'r_elbow' is neither ground, child, parent, a body of model '{}' nor one of the joint's frames", model.name)
    );
}
