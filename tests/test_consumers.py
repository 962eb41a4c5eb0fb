"""The URDF in the tools its users have: PyBullet, Pinocchio, yourdfpy and MuJoCo load the
build's URDF (relative mesh paths) and the ROS 2 package's (package:// URIs) and agree on
the total mass (0.1 %) and on the tip frames at three poses (0.5 mm); the ROS package's
package.xml validates against the format-3 schema and with catkin_pkg."""

from __future__ import annotations

import ast
import importlib.util
import json
import shutil
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from conftest import PARAMS, sim_build

from dashcad.cli import cli
from dashcad.export.ros import PackageInfo, package_name, write_ros_package

DESIGNS = {"v7": ("th_tip", "if_tip", "mf_tip", "rf_tip"), "delta-pp": ("ee", "tip")}
DATA = Path(__file__).parent / "data"


def _have(module: str) -> bool:
    return importlib.util.find_spec(module) is not None


def needs(module: str, pip: str):
    return pytest.mark.skipif(not _have(module), reason=f"{pip} is not installed (pip install {pip})")


# ---- the URDF as each tool sees it: (total mass kg, [{tip: xyz m} per pose], notes) --------

def urdf_facts(path: Path):
    root = ET.parse(path).getroot()
    joints = [(j.get("name"), float(j.find("limit").get("lower")), float(j.find("limit").get("upper")))
              for j in root.findall("joint") if j.get("type") in ("revolute", "prismatic")]
    mass = sum(float(lk.find("inertial/mass").get("value")) for lk in root.findall("link")
               if lk.find("inertial/mass") is not None)
    children = {j.find("child").get("link") for j in root.findall("joint")}
    base = next(lk.get("name") for lk in root.findall("link") if lk.get("name") not in children)
    return joints, mass, base


def poses(joints) -> list[dict[str, float]]:
    """Zero, 40 % of each limit, and a seeded random pose inside 80 % of the limits."""
    rng = np.random.default_rng(7)
    return [{n: 0.0 for n, _, _ in joints},
            {n: 0.4 * (hi if hi > 0 else lo) for n, lo, hi in joints},
            {n: float(rng.uniform(0.8 * lo, 0.8 * hi)) for n, lo, hi in joints}]


def in_pybullet(path: Path, tips, P, package_dirs):
    import pybullet as pb
    cid = pb.connect(pb.DIRECT)
    try:
        flags = pb.URDF_USE_INERTIA_FROM_FILE
        # a fixed base reports the base link's mass as 0: the mass comes from a floating copy
        free = pb.loadURDF(str(path), useFixedBase=False, flags=flags, physicsClientId=cid)
        body = pb.loadURDF(str(path), useFixedBase=True, flags=flags, physicsClientId=cid)
        n = pb.getNumJoints(body, physicsClientId=cid)
        info = [pb.getJointInfo(body, j, physicsClientId=cid) for j in range(n)]
        mass = sum(pb.getDynamicsInfo(free, j, physicsClientId=cid)[0] for j in range(-1, n))
        link = {i[12].decode(): i[0] for i in info}
        joint = {i[1].decode(): i[0] for i in info}
        meshes = sum(1 for j in range(-1, n) for c in pb.getCollisionShapeData(body, j, physicsClientId=cid)
                     if c[2] == pb.GEOM_MESH)
        out = []
        for q in P:
            for name, v in q.items():
                pb.resetJointState(body, joint[name], v, physicsClientId=cid)
            # [4] is the link frame ([0] would be its centre of mass)
            out.append({t: np.array(pb.getLinkState(body, link[t], computeForwardKinematics=True,
                                                    physicsClientId=cid)[4]) for t in tips})
        return mass, out, f"{meshes} collision meshes"
    finally:
        pb.disconnect(cid)


def in_pinocchio(path: Path, tips, P, package_dirs):
    import pinocchio as pin
    model = pin.buildModelFromUrdf(str(path))
    geoms = [pin.buildGeomFromUrdf(model, str(path), kind, package_dirs=[str(d) for d in package_dirs])
             for kind in (pin.GeometryType.VISUAL, pin.GeometryType.COLLISION)]
    data = model.createData()
    # computeTotalMass leaves out a fixed root link (its inertia sits on the universe joint)
    mass = sum(inertia.mass for inertia in model.inertias)
    out = []
    for q in P:
        qv = pin.neutral(model)
        for name, v in q.items():
            qv[model.joints[model.getJointId(name)].idx_q] = v
        pin.forwardKinematics(model, data, qv)
        pin.updateFramePlacements(model, data)
        out.append({t: data.oMf[model.getFrameId(t)].translation.copy() for t in tips})
    return mass, out, f"{geoms[0].ngeoms} visual, {geoms[1].ngeoms} collision geometries"


def in_yourdfpy(path: Path, tips, P, package_dirs):
    import yourdfpy
    u = yourdfpy.URDF.load(str(path), load_meshes=True, build_scene_graph=True)
    mass = sum(lk.inertial.mass for lk in u.robot.links if lk.inertial is not None and lk.inertial.mass is not None)
    base = u.base_link
    out = []
    for q in P:
        u.update_cfg(q)
        out.append({t: u.get_transform(frame_to=t, frame_from=base)[:3, 3].copy() for t in tips})
    return mass, out, f"{len(u.scene.geometry)} scene geometries"


def in_mujoco(path: Path, tips, P, package_dirs):
    import mujoco
    text = path.read_text(encoding="utf-8")
    uris = sorted({m.get("filename") for m in ET.fromstring(text).iter("mesh")})
    if any(u.startswith("package://") for u in uris):
        # MuJoCo cannot open package:// itself: it is handed the files keyed by their URI
        assets = {u: next(Path(d, u.removeprefix("package://")).read_bytes() for d in package_dirs
                          if Path(d, u.removeprefix("package://")).is_file()) for u in uris}
        m = mujoco.MjModel.from_xml_string(text, assets=assets)
    else:
        m = mujoco.MjModel.from_xml_path(str(path))
    d = mujoco.MjData(m)
    out = []
    for q in P:
        d.qpos[:] = m.qpos0
        for name, v in q.items():
            d.qpos[m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)]] = v
        mujoco.mj_kinematics(m, d)
        out.append({t: d.xpos[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, t)].copy() for t in tips})
    return float(m.body_mass.sum()), out, f"{m.nbody} bodies, {m.nmesh} meshes"


CONSUMERS = {
    "pybullet": (in_pybullet, needs("pybullet", "pybullet")),
    "pinocchio": (in_pinocchio, needs("pinocchio", "pin")),
    "yourdfpy": (in_yourdfpy, needs("yourdfpy", "yourdfpy")),
    "mujoco": (in_mujoco, needs("mujoco", "mujoco")),
}


@pytest.fixture(scope="module")
def urdfs(sim_root, tmp_path_factory):
    """Per design: the build's URDF (relative meshes; package_dirs = its folder) and the
    ROS package's (package:// URIs; package_dirs = the folder holding the package)."""
    ros = tmp_path_factory.mktemp("ros")
    out = {}
    for name in DESIGNS:
        folder = sim_build(name, sim_root)
        rel = json.loads((folder / "manifest.json").read_text())["targets"]["sim"]["urdf"]
        robot = ET.parse(folder / rel).getroot().get("name")
        pkg = write_ros_package(folder / "sim", rel, ros, PackageInfo(package_name(robot), "0.1.0", "test",
                                                                      "dashcad user", "user@example.com", "MIT"))
        out[name] = {"relative": (folder / rel, [folder / "sim"]),
                     "package": (pkg / "urdf" / f"{robot}.urdf", [ros]),
                     "model_mass_kg": json.loads((folder / "manifest.json").read_text())["targets"]["sim"][
                         "total_mass_kg"]}
    return out


_SEEN: dict = {}


@pytest.mark.parametrize("variant", ["relative", "package"])
@pytest.mark.parametrize("name", sorted(DESIGNS))
@pytest.mark.parametrize("tool", [pytest.param(k, marks=v[1]) for k, v in CONSUMERS.items()])
def test_consumer_loads_mass_and_tips(tool, name, variant, urdfs):
    path, package_dirs = urdfs[name][variant]
    joints, urdf_mass, _ = urdf_facts(path)
    P = poses(joints)
    mass, tips, note = CONSUMERS[tool][0](path, DESIGNS[name], P, package_dirs)
    assert mass == pytest.approx(urdf_mass, rel=1e-3)
    assert mass == pytest.approx(urdfs[name]["model_mass_kg"], rel=1e-3)
    assert not note.startswith("0 ")  # meshes found
    ref = _SEEN.setdefault((name, variant), (tool, tips))
    dev = max(np.linalg.norm(tips[k][t] - ref[1][k][t]) for k in range(len(P)) for t in DESIGNS[name])
    print(f"{tool} {name} {variant}: {mass:.6f} kg (URDF {urdf_mass:.6f}), {note}; tips within {dev * 1000:.2e} mm "
          f"of {ref[0]}; pose 1 {DESIGNS[name][0]} at {np.round(tips[1][DESIGNS[name][0]] * 1000, 2)} mm")
    assert dev * 1000 < 0.5, f"{tool} differs from {ref[0]} by {dev * 1000:.3f} mm"
    assert max(np.linalg.norm(tips[1][t] - tips[0][t]) for t in DESIGNS[name]) > 5e-3  # the poses move the tips


@needs("pybullet", "pybullet")
def test_frame_links_weigh_next_to_nothing_in_pybullet(urdfs):
    """PyBullet gives a link without <inertial> 1 kg: every frame link has a tiny one."""
    for name in DESIGNS:
        path, _ = urdfs[name]["relative"]
        root = ET.parse(path).getroot()
        assert all(lk.find("inertial") is not None for lk in root.findall("link"))
        mass, _, _ = in_pybullet(path, (), [], [])
        assert mass == pytest.approx(urdfs[name]["model_mass_kg"], rel=1e-3)


def test_joints_carry_the_models_damping(urdfs):
    root = ET.parse(urdfs["v7"]["relative"][0]).getroot()
    moving = [j for j in root.findall("joint") if j.get("type") != "fixed"]
    assert moving and all(float(j.find("dynamics").get("damping")) > 0 for j in moving)
    assert "URDF cannot hold flexure stiffness" in (urdfs["v7"]["relative"][0]).read_text()


@needs("pinocchio", "pin")
@needs("pybullet", "pybullet")
def test_export_urdf_with_file_uris_loads_anywhere(tmp_path):
    """`dashcad export urdf --mesh-uri file://`: absolute URIs, read from any folder by
    Pinocchio without package_dirs and by PyBullet."""
    build = tmp_path / "out"
    r = CliRunner().invoke(cli, ["--params", str(PARAMS), "export", "urdf", "delta-pp", "--build-dir", str(build),
                                 "--collision", "hull", "-q", "-o", str(tmp_path / "elsewhere" / "d.urdf")])
    assert r.exit_code == 0, r.output
    path = tmp_path / "elsewhere" / "d.urdf"
    files = [m.get("filename") for m in ET.parse(path).getroot().iter("mesh")]
    assert files and all(f.startswith("file:///") and Path(f[7:]).is_file() for f in files)
    assert "URDF cannot hold flexure stiffness" in path.read_text()  # the note every URDF carries
    import pinocchio as pin
    model = pin.buildModelFromUrdf(str(path))
    assert pin.buildGeomFromUrdf(model, str(path), pin.GeometryType.COLLISION).ngeoms > 0
    mass, _, _ = in_pybullet(path, (), [], [])
    assert mass == pytest.approx(urdf_facts(path)[1], rel=1e-3)
    r = CliRunner().invoke(cli, ["--params", str(PARAMS), "export", "urdf", "delta-pp", "--mesh-uri", "http://x/"])
    assert r.exit_code == 2 and "--mesh-uri" in r.stderr and "fix:" in r.stderr


# ---- the ROS 2 package -----------------------------------------------------------------

@pytest.fixture(scope="module")
def ros_package(tmp_path_factory):
    out = tmp_path_factory.mktemp("ws") / "src"
    r = CliRunner().invoke(cli, ["--params", str(PARAMS), "export", "ros", "v7", "--out", str(out), "--build-dir",
                                 str(out.parent / "build"), "--collision", "hull", "-q"])
    assert r.exit_code == 0, r.output
    return out / "dash_v7_description"


def test_ros_package_layout(ros_package):
    p = ros_package
    for rel in ("package.xml", "CMakeLists.txt", "urdf/dash_v7.urdf", "launch/display.launch.py",
                "rviz/display.rviz", "config/actuation.yaml"):
        assert (p / rel).is_file(), rel
    text = (p / "urdf/dash_v7.urdf").read_text()
    files = [m.get("filename") for m in ET.fromstring(text).iter("mesh")]
    assert files and all(f.startswith("package://dash_v7_description/meshes/") for f in files)
    assert "URDF cannot hold flexure stiffness" in text  # the note every URDF carries
    assert all((p / f.removeprefix("package://dash_v7_description/")).is_file() for f in files)
    launch = (p / "launch/display.launch.py").read_text()
    tree = ast.parse(launch)
    assert any(isinstance(n, ast.FunctionDef) and n.name == "generate_launch_description" for n in tree.body)
    for node in ("robot_state_publisher", "joint_state_publisher_gui", "rviz2", "dash_v7.urdf"):
        assert node in launch
    cmake = (p / "CMakeLists.txt").read_text()
    assert "project(dash_v7_description" in cmake and "ament_package()" in cmake
    assert all((p / d).is_dir() for d in cmake.split("install(DIRECTORY ")[1].split("\n")[0].split())
    assert "Fixed Frame: palm" in (p / "rviz/display.rviz").read_text()


@pytest.mark.skipif(shutil.which("xmllint") is None, reason="xmllint is not installed (apt-get install libxml2-utils)")
def test_package_xml_validates_against_the_format_3_schema(ros_package, tmp_path):
    r = subprocess.run(["xmllint", "--noout", "--schema", str(DATA / "package_format3.xsd"),
                        str(ros_package / "package.xml")], capture_output=True, text=True)
    assert r.returncode == 0 and "validates" in r.stderr, r.stderr
    bad = tmp_path / "package.xml"  # the schema is not a rubber stamp
    bad.write_text((ros_package / "package.xml").read_text().replace("dash_v7_description", "dash-v7"))
    r = subprocess.run(["xmllint", "--noout", "--schema", str(DATA / "package_format3.xsd"), str(bad)],
                       capture_output=True, text=True)
    assert r.returncode != 0 and "pattern" in r.stderr


@needs("catkin_pkg", "catkin_pkg")
def test_package_xml_parses_with_catkin_pkg(ros_package):
    from catkin_pkg.package import parse_package
    pkg = parse_package(str(ros_package))
    pkg.validate()
    assert (pkg.name, pkg.package_format, pkg.get_build_type()) == ("dash_v7_description", 3, "ament_cmake")
    assert {"robot_state_publisher", "joint_state_publisher_gui", "rviz2"} <= {d.name for d in pkg.exec_depends}


@pytest.mark.skipif(shutil.which("check_urdf") is None, reason="check_urdf is not installed (liburdfdom-tools)")
def test_urdfdom_parses_the_package_urdf(ros_package):
    """urdfdom is the parser robot_state_publisher and RViz use."""
    r = subprocess.run(["check_urdf", str(ros_package / "urdf/dash_v7.urdf")], capture_output=True, text=True)
    assert r.returncode == 0 and "Successfully Parsed XML" in r.stdout, r.stdout + r.stderr


def test_ros_package_names():
    assert package_name("dash_v7") == "dash_v7_description"
    assert package_name("delta-pp") == "delta_pp_description"
    assert package_name("7 Fingers!") == "robot_7_fingers_description"
    r = CliRunner().invoke(cli, ["--params", str(PARAMS), "export", "ros", "v7", "--name", "Bad-Name"])
    assert r.exit_code == 2 and "not a ROS package name" in r.stderr
