//! `slosh-ecs SCENE.ron`: runs a scene and logs it to MCAP. See `slosh-ecs --help`.

fn main() {
    std::process::exit(slosh_ecs::cli::main());
}
