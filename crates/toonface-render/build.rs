//! Compiles the GLSL shaders in `shaders/` to SPIR-V with naga (pure Rust,
//! so a fresh machine needs no shader compiler installed). The SPIR-V lands
//! in OUT_DIR and is embedded with `include_bytes!`.

use std::path::Path;

fn compile(name: &str, stage: naga::ShaderStage) {
    let path = Path::new("shaders").join(name);
    println!("cargo:rerun-if-changed={}", path.display());
    let source =
        std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut frontend = naga::front::glsl::Frontend::default();
    let module = frontend
        .parse(&naga::front::glsl::Options::from(stage), &source)
        .unwrap_or_else(|e| panic!("{}: {}", path.display(), e.emit_to_string(&source)));
    let info = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::all(),
    )
    .validate(&module)
    .unwrap_or_else(|e| panic!("{}: {}", path.display(), e.emit_to_string(&source)));
    let mut options = naga::back::spv::Options {
        lang_version: (1, 0),
        ..Default::default()
    };
    // naga flips y by default to turn GL conventions into Vulkan's; our
    // shaders are written for Vulkan (y down in clip space) already.
    options
        .flags
        .remove(naga::back::spv::WriterFlags::ADJUST_COORDINATE_SPACE);
    let pipeline = naga::back::spv::PipelineOptions {
        shader_stage: stage,
        entry_point: "main".into(),
    };
    let words = naga::back::spv::write_vec(&module, &info, &options, Some(&pipeline))
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let bytes: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).collect();
    let out = Path::new(&std::env::var("OUT_DIR").expect("cargo sets OUT_DIR"))
        .join(format!("{name}.spv"));
    std::fs::write(&out, bytes).unwrap_or_else(|e| panic!("{}: {e}", out.display()));
}

fn main() {
    compile("face.vert", naga::ShaderStage::Vertex);
    compile("face.frag", naga::ShaderStage::Fragment);
    compile("head.vert", naga::ShaderStage::Vertex);
    compile("head.frag", naga::ShaderStage::Fragment);
}
