//! Every shader parses and validates with naga (no GPU needed), and every GPU
//! struct matches its WGSL layout: size and member offsets.

#![allow(clippy::unwrap_used)] // Test helpers: a panic is the failure report.

use std::mem::{offset_of, size_of};

use flockfield::render::gpu_data::{
    AttractionCode, FieldBoid, FieldObstacle, FieldParams, FieldPipelineKey, FieldShader,
    FieldWall, SHAPE_INSTANCE_ATTRIBUTES, ShapeGlobals, ShapeInstance, ShapeKind, Space,
};
use flockfield::render::{heatmap, instances};

fn validate(name: &str, source: &str) -> naga::Module {
    let module = naga::front::wgsl::parse_str(source).unwrap_or_else(|error| {
        panic!("{name}: {}", error.emit_to_string(source));
    });
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::default(),
    )
    .validate(&module)
    .unwrap_or_else(|error| panic!("{name}: {}", error.emit_to_string(source)));
    module
}

#[test]
fn every_shader_file_validates() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    let mut count = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "wgsl") {
            let source = std::fs::read_to_string(&path).unwrap();
            // Shaders use the colormap helpers; validate each as the pipelines build it.
            let full = if path.ends_with("colormap.wgsl") {
                source
            } else {
                format!("{}\n{source}", include_str!("../../shaders/colormap.wgsl"))
            };
            validate(&path.display().to_string(), &full);
            count += 1;
        }
    }
    assert!(count >= 3, "found only {count} shaders");
}

/// (size, [(member, offset)]) of the WGSL struct `name`.
fn layout_of(module: &naga::Module, name: &str) -> (u32, Vec<(String, u32)>) {
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(module.to_ctx()).unwrap();
    for (handle, ty) in module.types.iter() {
        if ty.name.as_deref() == Some(name)
            && let naga::TypeInner::Struct { members, span } = &ty.inner
        {
            let _ = &layouter[handle];
            return (
                *span,
                members
                    .iter()
                    .map(|m| (m.name.clone().unwrap_or_default(), m.offset))
                    .collect(),
            );
        }
    }
    panic!("no struct {name}");
}

#[test]
fn gpu_structs_match_their_wgsl_layouts() {
    let heatmap = validate("heatmap", &heatmap::shader_source());
    let shapes = validate("shapes", &instances::shader_source());

    let check = |module: &naga::Module, wgsl: &str, size: usize, offsets: &[(&str, usize)]| {
        let (span, members) = layout_of(module, wgsl);
        assert_eq!(span as usize, size, "{wgsl}: size");
        assert_eq!(members.len(), offsets.len(), "{wgsl}: member count");
        for ((name, offset), (expected_name, expected)) in members.iter().zip(offsets) {
            assert_eq!(name, expected_name, "{wgsl}: member order");
            assert_eq!(*offset as usize, *expected, "{wgsl}.{name}: offset");
        }
    };
    check(
        &heatmap,
        "FieldParams",
        size_of::<FieldParams>(),
        &[
            (
                "world_from_ndc_scale",
                offset_of!(FieldParams, world_from_ndc_scale),
            ),
            (
                "world_from_ndc_offset",
                offset_of!(FieldParams, world_from_ndc_offset),
            ),
            ("viewport_px", offset_of!(FieldParams, viewport_px)),
            ("boid_ring2", offset_of!(FieldParams, boid_ring2)),
            (
                "contours_per_decade",
                offset_of!(FieldParams, contours_per_decade),
            ),
            ("log10_range", offset_of!(FieldParams, log10_range)),
            ("padding", offset_of!(FieldParams, padding)),
        ],
    );
    check(
        &heatmap,
        "FieldBoid",
        size_of::<FieldBoid>(),
        &[
            ("position", offset_of!(FieldBoid, position)),
            ("target_pos", offset_of!(FieldBoid, target)),
            ("alpha", offset_of!(FieldBoid, alpha)),
            ("beta", offset_of!(FieldBoid, beta)),
            ("speed_terms", offset_of!(FieldBoid, speed_terms)),
            ("alpha_wall", offset_of!(FieldBoid, alpha_wall)),
        ],
    );
    check(
        &heatmap,
        "FieldObstacle",
        size_of::<FieldObstacle>(),
        &[
            ("center", offset_of!(FieldObstacle, center)),
            ("ring2", offset_of!(FieldObstacle, ring2)),
            ("padding", offset_of!(FieldObstacle, padding)),
        ],
    );
    check(
        &heatmap,
        "FieldWall",
        size_of::<FieldWall>(),
        &[
            ("a", offset_of!(FieldWall, a)),
            ("b", offset_of!(FieldWall, b)),
            ("ring2", offset_of!(FieldWall, ring2)),
            ("padding", offset_of!(FieldWall, padding)),
        ],
    );
    check(
        &shapes,
        "ShapeGlobals",
        size_of::<ShapeGlobals>(),
        &[
            (
                "ndc_from_world_scale",
                offset_of!(ShapeGlobals, ndc_from_world_scale),
            ),
            (
                "ndc_from_world_offset",
                offset_of!(ShapeGlobals, ndc_from_world_offset),
            ),
            ("viewport_px", offset_of!(ShapeGlobals, viewport_px)),
            ("padding", offset_of!(ShapeGlobals, padding)),
        ],
    );
}

/// The vertex format that feeds a WGSL scalar or vector type.
fn vertex_format_of(module: &naga::Module, ty: naga::Handle<naga::Type>) -> wgpu::VertexFormat {
    use naga::{ScalarKind, TypeInner, VectorSize};
    use wgpu::VertexFormat as F;
    match module.types[ty].inner {
        TypeInner::Scalar(scalar) => match scalar.kind {
            ScalarKind::Float => F::Float32,
            ScalarKind::Uint => F::Uint32,
            ScalarKind::Sint => F::Sint32,
            other => panic!("no vertex format for {other:?}"),
        },
        TypeInner::Vector { size, scalar } => match (scalar.kind, size) {
            (ScalarKind::Float, VectorSize::Bi) => F::Float32x2,
            (ScalarKind::Float, VectorSize::Tri) => F::Float32x3,
            (ScalarKind::Float, VectorSize::Quad) => F::Float32x4,
            (ScalarKind::Uint, VectorSize::Bi) => F::Uint32x2,
            (ScalarKind::Uint, VectorSize::Quad) => F::Uint32x4,
            other => panic!("no vertex format for {other:?}"),
        },
        ref other => panic!("no vertex format for {other:?}"),
    }
}

#[test]
fn shape_instances_match_the_wgsl_vertex_input_by_name() {
    let shapes = validate("shapes", &instances::shader_source());
    let members = shapes
        .types
        .iter()
        .find_map(|(_, ty)| match &ty.inner {
            naga::TypeInner::Struct { members, .. } if ty.name.as_deref() == Some("Instance") => {
                Some(members.clone())
            }
            _ => None,
        })
        .expect("struct Instance in shapes.wgsl");
    assert_eq!(
        members.len(),
        SHAPE_INSTANCE_ATTRIBUTES.len(),
        "Instance members vs Rust attributes"
    );
    for member in &members {
        let name = member.name.clone().unwrap_or_default();
        let Some(naga::Binding::Location { location, .. }) = member.binding else {
            panic!("Instance.{name} has no @location");
        };
        let (_, attribute) = SHAPE_INSTANCE_ATTRIBUTES
            .iter()
            .find(|(rust_name, _)| *rust_name == name)
            .unwrap_or_else(|| panic!("Instance.{name} has no Rust attribute of that name"));
        assert_eq!(attribute.shader_location, location, "{name}: location");
        assert_eq!(
            attribute.format,
            vertex_format_of(&shapes, member.ty),
            "{name}: format"
        );
    }
    // The attributes tile the Rust struct: each starts where the previous ends.
    let mut end = 0;
    for (name, attribute) in SHAPE_INSTANCE_ATTRIBUTES {
        assert_eq!(attribute.offset, end, "{name}: offset");
        end += attribute.format.size();
    }
    assert_eq!(
        end as usize,
        size_of::<ShapeInstance>(),
        "no bytes left over"
    );
}

#[test]
fn shape_codes_match_their_wgsl_constants() {
    let shapes = validate("shapes", &instances::shader_source());
    for kind in ShapeKind::ALL {
        assert_eq!(
            wgsl_u32(&shapes, kind.wgsl_name()),
            Some(kind as u32),
            "{}",
            kind.wgsl_name()
        );
    }
    for space in Space::ALL {
        assert_eq!(
            wgsl_u32(&shapes, space.wgsl_name()),
            Some(space as u32),
            "{}",
            space.wgsl_name()
        );
    }
}

/// The value of a WGSL `const NAME: u32 = …u;` or the default of `override NAME: u32 = …u;`.
fn wgsl_u32(module: &naga::Module, name: &str) -> Option<u32> {
    let literal = |handle| match module.global_expressions[handle] {
        naga::Expression::Literal(naga::Literal::U32(value)) => Some(value),
        _ => None,
    };
    module
        .constants
        .iter()
        .find(|(_, constant)| constant.name.as_deref() == Some(name))
        .and_then(|(_, constant)| literal(constant.init))
}

#[test]
fn heatmap_constants_and_overrides_match_the_rust_side() {
    let heatmap = validate("heatmap", &heatmap::shader_source());
    // The attraction codes.
    for code in [AttractionCode::Log, AttractionCode::Quadratic] {
        assert_eq!(
            wgsl_u32(&heatmap, code.wgsl_name()),
            Some(code as u32),
            "{} in heatmap.wgsl",
            code.wgsl_name()
        );
    }
    // Every pipeline constant the Rust side sets is an `override` of the
    // shader, and every `override` is set (none is left at its default).
    let key = FieldPipelineKey {
        shader: FieldShader::Boid,
        boid_count: 10,
        obstacle_count: 2,
        wall_count: 1,
        attraction: AttractionCode::Log,
        contours: true,
        factorised_gains: true,
        selected_boid: 3,
        colormap: 1,
        hatch: false,
        paper: true,
        uniform_scene: true,
    };
    let mut set: Vec<&str> = key.constants().iter().map(|(name, _)| *name).collect();
    let mut declared: Vec<String> = heatmap
        .overrides
        .iter()
        .filter_map(|(_, o)| o.name.clone())
        .collect();
    set.sort_unstable();
    declared.sort_unstable();
    assert_eq!(
        set, declared,
        "pipeline constants vs heatmap.wgsl overrides"
    );
    // The shader's uniform struct has no member that a branch could read as a
    // mode: the counts and flags live in the overrides (see render::heatmap).
    let (_, members) = layout_of(&heatmap, "FieldParams");
    for (name, _) in members {
        assert!(
            !name.contains("count") && !name.contains("flag") && !name.contains("mode"),
            "FieldParams.{name}: control-flow values belong in the pipeline constants"
        );
    }
}
