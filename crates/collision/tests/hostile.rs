//! Regression tests of issue 13 (hostile and extreme input), named after the item they pin.

mod common;

use common::{geometry_error, mesh, one_link_robot, write};
use modik_collision::{AllowedPairs, CollisionOptions, Error, Obstacles, SelfCollision};

#[test]
fn issue_13_5_obstacle_names_are_checked_in_linear_time() {
    // 100 000 obstacles took 28 s (a scan of all earlier names per obstacle)
    let n = 100_000;
    let mut text = String::from("(obstacles: [");
    for i in 0..n {
        text += &format!("(name: \"o{i}\", shape: Sphere(radius: 0.01), xyz: ({i}e-5, 0, 0)),");
    }
    let unique = Obstacles::from_ron_str(&format!("{text}])")).unwrap();
    unique.validate().unwrap();
    assert_eq!(unique.obstacles.len(), n);
    // the repeated name at the very end is still found
    let repeated = Obstacles::from_ron_str(&format!(
        "{text}(name: \"o7\", shape: Sphere(radius: 0.01))])"
    ))
    .unwrap();
    let e = repeated.validate().unwrap_err();
    assert!(
        matches!(e, Error::InvalidObstacle { ref name, .. } if name == "o7"),
        "{e:?}"
    );
}

#[test]
fn issue_13_6_obstacle_and_acm_files_must_be_regular_and_bounded() {
    let dev_zero = std::path::Path::new("/dev/zero");
    for e in [
        Obstacles::from_ron_file(dev_zero).unwrap_err(),
        AllowedPairs::load_ron(dev_zero).unwrap_err(),
    ] {
        let msg = e.to_string();
        assert!(
            msg.contains("/dev/zero") && msg.contains("character device"),
            "{msg}"
        );
    }
    let dir = tempfile::tempdir().unwrap();
    let big = dir.path().join("big.ron");
    let file = std::fs::File::create(&big).unwrap();
    // sparse: 64 MiB + 1 byte without writing them
    file.set_len(modik_io::FileKind::Obstacles.cap() + 1)
        .unwrap();
    let msg = Obstacles::from_ron_file(&big).unwrap_err().to_string();
    assert!(msg.contains("64 MiB") && msg.contains("obstacles"), "{msg}");
}

#[test]
fn issue_13_8_angles_obey_the_magnitude_rule() {
    let e = Obstacles::from_ron_str(
        r#"(obstacles: [(name: "t", shape: Sphere(radius: 0.1), rpy: (1e308, 0, 0))])"#,
    )
    .unwrap()
    .validate()
    .unwrap_err();
    assert!(e.to_string().contains("1e308"), "{e}");
    let dir = tempfile::tempdir().unwrap();
    let e = geometry_error(
        &dir,
        r#"<collision><origin rpy="0 1e308 0"/><geometry><sphere radius="0.1"/></geometry></collision>"#,
    );
    assert!(e.contains("link `a`") && e.contains("1e308"), "{e}");
}

#[test]
fn issue_13_also_mesh_on_a_device_says_what_it_is() {
    // "/dev/zero" was reported as "not found" though it exists
    let dir = tempfile::tempdir().unwrap();
    let e = geometry_error(&dir, &mesh("/dev/zero"));
    assert!(
        e.contains("/dev/zero") && e.contains("character device") && !e.contains("not found"),
        "{e}"
    );
}

#[test]
fn issue_13_also_package_paths_cannot_escape_the_package() {
    let dir = tempfile::tempdir().unwrap();
    // a real package beside the URDF, and a secret file outside it
    std::fs::create_dir_all(dir.path().join("kit/meshes")).unwrap();
    write(&dir, "secret.stl", b"solid s\nendsolid s\n");
    for filename in [
        "package://kit/../secret.stl",
        "package://kit/meshes/../../secret.stl",
        "package://kit//etc/passwd.stl",
        "package://../secret.stl",
    ] {
        let e = geometry_error(&dir, &mesh(filename));
        assert!(
            e.contains("outside") || e.contains("not a package name"),
            "{filename}: {e}"
        );
    }
}

#[test]
fn issue_13_also_mesh_vertex_coordinates_obey_the_magnitude_rule() {
    let dir = tempfile::tempdir().unwrap();
    write(
        &dir,
        "far.obj",
        b"v 0 0 0\nv 3e38 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\n",
    );
    let e = geometry_error(&dir, &mesh("far.obj"));
    assert!(e.contains("far.obj") && e.contains("beyond"), "{e}");
    // the rule applies after scaling: 2 km in millimetres scaled to metres is fine
    write(
        &dir,
        "mm.obj",
        b"v 0 0 0\nv 2e6 0 0\nv 0 2e6 0\nv 0 0 2e6\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n",
    );
    let (robot, chain) = one_link_robot(
        &dir,
        r#"<collision><geometry><mesh filename="mm.obj" scale="0.001 0.001 0.001"/></geometry></collision>"#,
    );
    let options = CollisionOptions {
        urdf_dir: dir.path().to_path_buf(),
        acm_samples: 0,
        ..Default::default()
    };
    SelfCollision::new(&robot, &chain, &options).unwrap();
}
