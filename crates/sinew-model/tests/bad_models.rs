//! Bad model files give an error naming the file, the line and the element, never a panic.

use sinew_model::io::osim::parse_osim;
use std::path::Path;

const HEADER: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<OpenSimDocument Version="40000">
<Model name="m">
<Ground name="ground"/>
<BodySet name="bodyset"><objects>
<Body name="link"><mass>1</mass><mass_center>0 -0.5 0</mass_center><inertia>0.1 0.1 0.1 0 0 0</inertia></Body>
</objects></BodySet>
<JointSet name="jointset"><objects>
<PinJoint name="pin">
<socket_parent_frame>ground_offset</socket_parent_frame>
<socket_child_frame>link_offset</socket_child_frame>
<coordinates><Coordinate name="q"><range>-3 3</range></Coordinate></coordinates>
<frames>
<PhysicalOffsetFrame name="ground_offset"><socket_parent>/ground</socket_parent></PhysicalOffsetFrame>
<PhysicalOffsetFrame name="link_offset"><socket_parent>/bodyset/link</socket_parent></PhysicalOffsetFrame>
</frames>
</PinJoint>
</objects></JointSet>
"#;

fn err(text: &str) -> String {
    parse_osim(text, Path::new("bad.osim")).expect_err("must be rejected").to_string()
}

#[test]
fn a_good_model_parses() {
    let m = parse_osim(&format!("{HEADER}</Model></OpenSimDocument>"), Path::new("good.osim")).unwrap();
    assert_eq!(m.coordinates.len(), 1);
}

#[test]
fn malformed_xml_names_file_line_and_column() {
    let e = err("<OpenSimDocument Version=\"40000\">\n<Model name=\"m\">\n<BodySet>\n</Model>");
    assert!(e.starts_with("bad.osim: malformed XML") && e.contains("4:"), "{e}");
}

#[test]
fn unsupported_force_is_an_error_not_ignored() {
    let e = err(&format!("{HEADER}<ForceSet><objects>\n<ZoomForce name=\"lim\"/>\n</objects></ForceSet></Model></OpenSimDocument>"));
    assert!(e.contains("bad.osim:20") && e.contains("<ZoomForce name=\"lim\">") && e.contains("not supported"), "{e}");
}

#[test]
fn unsupported_joint_is_an_error() {
    let text = HEADER.replace("<PinJoint name=\"pin\">", "<ZoomJoint name=\"pin\">").replace("</PinJoint>", "</ZoomJoint>");
    let e = err(&format!("{text}</Model></OpenSimDocument>"));
    assert!(e.contains("bad.osim:9") && e.contains("joint type 'ZoomJoint' is not supported"), "{e}");
}

#[test]
fn path_point_on_a_missing_body_names_point_and_body() {
    let e = err(&format!(
        "{HEADER}<ForceSet><objects><PathSpring name=\"band\"><resting_length>0.1</resting_length><stiffness>100</stiffness><dissipation>0</dissipation>\n<GeometryPath name=\"path\"><PathPointSet><objects>\n<PathPoint name=\"p1\"><socket_parent_frame>/ground</socket_parent_frame><location>0 0 0</location></PathPoint>\n<PathPoint name=\"p2\"><socket_parent_frame>/bodyset/forearm</socket_parent_frame><location>0 0 0</location></PathPoint>\n</objects></PathPointSet></GeometryPath></PathSpring></objects></ForceSet></Model></OpenSimDocument>"
    ));
    assert!(e.contains("bad.osim:22") && e.contains("<PathPoint name=\"p2\">") && e.contains("'/bodyset/forearm'"), "{e}");
}

#[test]
fn bad_numbers_and_missing_properties_are_reported() {
    let text = HEADER.replace("<mass>1</mass>", "<mass>heavy</mass>");
    let e = err(&format!("{text}</Model></OpenSimDocument>"));
    assert!(e.contains("bad.osim:6") && e.contains("'heavy' is not a number"), "{e}");
    let text = HEADER.replace("<mass>1</mass>", "<mass>-2</mass>");
    assert!(err(&format!("{text}</Model></OpenSimDocument>")).contains("mass must be a finite number >= 0"));
    let e = err(&format!(
        "{HEADER}<ForceSet><objects><PathSpring name=\"band\"><stiffness>100</stiffness></PathSpring></objects></ForceSet></Model></OpenSimDocument>"
    ));
    assert!(e.contains("<resting_length> must be given"), "{e}");
}

#[test]
fn reference_to_a_missing_coordinate_is_reported() {
    let e = err(&format!("{HEADER}<ForceSet><objects>\n<CoordinateActuator name=\"motor\"><coordinate>knee</coordinate></CoordinateActuator>\n</objects></ForceSet></Model></OpenSimDocument>"));
    assert!(e.contains("bad.osim:20") && e.contains("coordinate 'knee'"), "{e}");
}

#[test]
fn not_an_opensim_file() {
    let e = err("<html><body/></html>");
    assert!(e.contains("not an OpenSim model"), "{e}");
}

#[test]
fn deeply_nested_xml_is_an_error_not_a_stack_overflow() {
    let text = format!(
        "<?xml version=\"1.0\"?><OpenSimDocument Version=\"40000\"><Model name=\"m\">{}{}</Model></OpenSimDocument>",
        "<a>".repeat(20000),
        "</a>".repeat(20000)
    );
    let e = sinew_model::io::osim::parse_osim(&text, std::path::Path::new("deep.osim")).unwrap_err().to_string();
    assert!(e.contains("deep.osim") && e.contains("nested deeper than 256") && e.contains("1:"), "{e}");
}

/// Physically invalid values: refused where OpenSim 4.6 refuses them (reversed range, default
/// outside the range, non-finite gravity), refused where they would poison every result
/// (a non-finite path point), warned about where OpenSim accepts them (negative inertia).
#[test]
fn physically_invalid_models_are_refused_or_warned_about() {
    let src = std::fs::read_to_string(sinew_model::reference::opensim_reference().join("arm26/arm26.osim")).unwrap();
    let path = std::path::Path::new("bad.osim");
    let opts = sinew_model::io::osim::LoadOptions { muscle_type: Some("Thelen2003Muscle_Deprecated".into()) };
    let load = |text: &str| sinew_model::io::osim::parse_osim_with(text, path, &opts);
    assert!(load(&src).unwrap().warnings.is_empty());
    let first_range = src.find("<range>").unwrap();
    let end = src[first_range..].find("</range>").unwrap() + first_range;
    let reversed = format!("{}<range> 1 -1{}", &src[..first_range], &src[end..]);
    let e = load(&reversed).unwrap_err().to_string();
    assert!(e.contains("bad.osim:") && e.contains("<range>") && e.contains("lower <= upper"), "{e}");
    let outside = src.replacen("<default_value>0</default_value>", "<default_value>100</default_value>", 1);
    if outside != src {
        let e = load(&outside).unwrap_err().to_string();
        assert!(e.contains("outside the range"), "{e}");
    }
    let g = src.find("<gravity>").unwrap();
    let ge = src[g..].find("</gravity>").unwrap() + g;
    let e = load(&format!("{}<gravity>0 NaN 0{}", &src[..g], &src[ge..])).unwrap_err().to_string();
    assert!(e.contains("<gravity>") && e.contains("finite"), "{e}");
    let l = src.find("<PathPoint").unwrap() + src[src.find("<PathPoint").unwrap()..].find("<location>").unwrap();
    let le = src[l..].find("</location>").unwrap() + l;
    let e = load(&format!("{}<location>0 inf 0{}", &src[..l], &src[le..])).unwrap_err().to_string();
    assert!(e.contains("<location>") && e.contains("finite"), "{e}");
    let i = src.rfind("<inertia_xx>").unwrap();
    let ie = src[i..].find("</inertia_xx>").unwrap() + i;
    let m = load(&format!("{}<inertia_xx>-1{}", &src[..i], &src[ie..])).unwrap();
    assert!(m.warnings.iter().any(|w| w.contains("negative principal moment")), "{:?}", m.warnings);
}

fn with_forces(forces: &str) -> String {
    format!("{HEADER}<ForceSet><objects>\n{forces}\n</objects></ForceSet></Model></OpenSimDocument>")
}

#[test]
fn coordinate_limit_force_on_a_missing_coordinate() {
    let e = err(&with_forces("<CoordinateLimitForce name=\"lim\"><coordinate>knee</coordinate></CoordinateLimitForce>"));
    assert!(e.contains("bad.osim:20") && e.contains("<CoordinateLimitForce name=\"lim\">") && e.contains("coordinate 'knee'"), "{e}");
}

#[test]
fn bushing_and_spring_on_a_missing_body() {
    let e = err(&with_forces("<BushingForce name=\"b\"><socket_frame1>/ground</socket_frame1><socket_frame2>/bodyset/thigh</socket_frame2></BushingForce>"));
    assert!(e.contains("bad.osim:20") && e.contains("<BushingForce name=\"b\">") && e.contains("'/bodyset/thigh'"), "{e}");
    let e = err(&with_forces(
        "<PointToPointSpring name=\"s\">\n<socket_body1>/bodyset/shank</socket_body1><socket_body2>/bodyset/link</socket_body2></PointToPointSpring>",
    ));
    assert!(e.contains("bad.osim:20") && e.contains("<PointToPointSpring name=\"s\">") && e.contains("'/bodyset/shank'"), "{e}");
}

#[test]
fn contact_force_on_a_missing_geometry_keeps_the_line_of_a_scoped_tag() {
    // `::` in tag names is legal for OpenSim; the reader keeps line numbers and prints the tag as written.
    let e = err(&with_forces(
        "<HuntCrossleyForce name=\"hc\">\n<HuntCrossleyForce::ContactParametersSet name=\"contact_parameters\"><objects>\n<HuntCrossleyForce::ContactParameters>\n<geometry>floor</geometry></HuntCrossleyForce::ContactParameters></objects></HuntCrossleyForce::ContactParametersSet></HuntCrossleyForce>",
    ));
    assert!(e.contains("bad.osim:22") && e.contains("<HuntCrossleyForce::ContactParameters>") && e.contains("contact geometry 'floor'"), "{e}");
}

#[test]
fn empty_numeric_element_takes_the_default() {
    let m = parse_osim(&with_forces("<PointToPointSpring name=\"s\"><socket_body1>/ground</socket_body1><socket_body2>/bodyset/link</socket_body2><stiffness/><rest_length> </rest_length></PointToPointSpring>"), Path::new("ok.osim")).unwrap();
    let sinew_model::ForceKind::PointToPointSpring(p) = &m.forces[0].kind else { panic!() };
    assert_eq!((p.stiffness_npm, p.rest_length_m), (1.0, 0.0));
    // A malformed (non-empty) value is still an error.
    let e = err(&with_forces("<PointToPointSpring name=\"s\"><socket_body1>/ground</socket_body1><socket_body2>/bodyset/link</socket_body2><stiffness>stiff</stiffness></PointToPointSpring>"));
    assert!(e.contains("bad.osim:20") && e.contains("'stiff' is not a number"), "{e}");
}

#[test]
fn bad_expression_names_the_element_and_the_character() {
    let e = err(&with_forces(
        "<ExpressionBasedCoordinateForce name=\"e\"><coordinate>q</coordinate>\n<expression>-10*q^3+w</expression></ExpressionBasedCoordinateForce>",
    ));
    assert!(e.contains("bad.osim:21") && e.contains("<expression>") && e.contains("unknown variable 'w'") && e.contains("character 9"), "{e}");
}

/// The 4.0 development documents (30505-30515) name sockets as `<connectors>` with a
/// `connectee_name`; they read like the 4.x `socket_*` elements.
#[test]
fn connectors_layout_reads_like_sockets() {
    let conn = |name: &str, v: &str| {
        format!("<connectors><Connector_PhysicalFrame_ name=\"{name}\"><connectee_name>{v}</connectee_name></Connector_PhysicalFrame_></connectors>")
    };
    let text = HEADER
        .replace("Version=\"40000\"", "Version=\"30510\"")
        .replace("<socket_parent_frame>ground_offset</socket_parent_frame>\n<socket_child_frame>link_offset</socket_child_frame>", "<connectors><Connector_PhysicalFrame_ name=\"parent_frame\"><connectee_name>ground_offset</connectee_name></Connector_PhysicalFrame_><Connector_PhysicalFrame_ name=\"child_frame\"><connectee_name>link_offset</connectee_name></Connector_PhysicalFrame_></connectors>")
        .replace("<socket_parent>/ground</socket_parent>", &conn("parent", "/ground"))
        .replace("<socket_parent>/bodyset/link</socket_parent>", &conn("parent", "/bodyset/link"));
    assert!(!text.contains("socket_"));
    // Sockets of forces, too (body1 through connectors, body2 through the 4.x element).
    let spring = format!(
        "<PointToPointSpring name=\"s\">{}<socket_body2>/bodyset/link</socket_body2><point2>0 -1 0</point2></PointToPointSpring>",
        conn("body1", "/ground")
    );
    let m = parse_osim(&format!("{text}<ForceSet><objects>{spring}</objects></ForceSet></Model></OpenSimDocument>"), Path::new("dev.osim")).unwrap();
    assert_eq!(m.joints.len(), 1);
    assert_eq!(m.joints[0].parent.idx(), 0);
    let sinew_model::ForceKind::PointToPointSpring(p) = &m.forces[0].kind else { panic!() };
    assert_eq!((p.body1.idx(), p.body2.idx()), (0, 1));
}

#[test]
fn delp_muscle_loads_its_parameters() {
    let m = parse_osim(&with_forces("<Delp1990Muscle_Deprecated name=\"d\"><max_isometric_force>300</max_isometric_force><time_scale>0.1</time_scale><mass>0.00287</mass>\n<GeometryPath name=\"path\"><PathPointSet><objects>\n<PathPoint name=\"p1\"><socket_parent_frame>/ground</socket_parent_frame><location>0 0 0</location></PathPoint>\n<PathPoint name=\"p2\"><socket_parent_frame>/bodyset/link</socket_parent_frame><location>0 0 0</location></PathPoint>\n</objects></PathPointSet></GeometryPath></Delp1990Muscle_Deprecated>"), Path::new("ok.osim")).unwrap();
    let sinew_model::ForceKind::Muscle { params, .. } = &m.forces[0].kind else { panic!() };
    let sinew_model::MuscleLaw::Delp1990Deprecated(d) = &params.law else { panic!() };
    assert_eq!((params.max_isometric_force_n, d.time_scale_s, d.mass, d.activation1), (300.0, Some(0.1), Some(0.00287), None));
}

#[test]
fn smooth_sphere_half_space_on_a_missing_geometry_names_the_element() {
    let e = err(&with_forces(
        "<SmoothSphereHalfSpaceForce name=\"foot\">\n<socket_sphere>/contactgeometryset/heel</socket_sphere><socket_half_space>/contactgeometryset/floor</socket_half_space></SmoothSphereHalfSpaceForce>",
    ));
    assert!(e.contains("bad.osim:20") && e.contains("<SmoothSphereHalfSpaceForce name=\"foot\">") && e.contains("contact geometry 'heel'"), "{e}");
    let e = err(&with_forces("<SmoothSphereHalfSpaceForce name=\"foot\"><socket_sphere>heel</socket_sphere></SmoothSphereHalfSpaceForce>"));
    assert!(e.contains("<SmoothSphereHalfSpaceForce name=\"foot\">") && e.contains("contact geometry 'heel'"), "{e}");
}

#[test]
fn smooth_sphere_half_space_with_zero_dissipation_and_smoothing_is_refused() {
    // Simbody's Hunt-Crossley smoothing multiplies 2/(3 dissipation): both zero is 0 * inf = NaN.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../sinew-analyses/tests/data/smooth_contact.osim");
    let text = std::fs::read_to_string(&path).unwrap();
    let start = text.find("<SmoothSphereHalfSpaceForce name=\"corner_smooth\">").unwrap();
    let (head, tail) = text.split_at(start);
    let tail = tail.replacen("<dissipation>1</dissipation>", "<dissipation>0</dissipation>", 1).replacen(
        "<hunt_crossley_smoothing>30</hunt_crossley_smoothing>",
        "<hunt_crossley_smoothing>0</hunt_crossley_smoothing>",
        1,
    );
    let e = err(&format!("{head}{tail}"));
    assert!(e.contains("corner_smooth") && e.contains("hunt_crossley_smoothing must be non-zero"), "{e}");
    // Either one alone is a valid model.
    let ok =
        format!("{head}{}", tail.replacen("<hunt_crossley_smoothing>0</hunt_crossley_smoothing>", "<hunt_crossley_smoothing>30</hunt_crossley_smoothing>", 1));
    parse_osim(&ok, Path::new("ok.osim")).unwrap();
}
