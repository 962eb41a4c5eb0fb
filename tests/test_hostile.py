"""A hostile-input corpus: bad files and command lines of every kind, through the real
``dashcad`` entry point, each in its own sandbox.

Every case states its exit code and the words its message must hold; every case is also
checked to write nothing outside its output folder (the whole sandbox and the folders
above it are compared before and after), to print no traceback, to finish in under
10 s and to stay under 1 GB of memory (peak RSS, with an address-space limit as a guard).

The cases run in one helper process that imports dashcad once and forks a child per
case (``python tests/test_hostile.py CASES.json RESULTS.json``), so the corpus costs
seconds, not minutes.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

TIME_LIMIT_S = 10.0
MEMORY_LIMIT_MB = 1024
REPO = Path(__file__).resolve().parents[1]


@dataclass
class Case:
    id: str
    argv: list[str]
    code: int
    words: list[str]
    files: dict = field(default_factory=dict)  # sandbox path -> str | bytes | Link | None (a folder)
    writes: tuple[str, ...] = ()  # sandbox paths the command may create outside out/
    forbid: tuple[str, ...] = ()  # words the message must not hold
    params: bool = True  # prepend --params params


@dataclass(frozen=True)
class Link:
    target: str  # absolute, or relative to the sandbox


def hand(body: str = "") -> str:
    return "schema_version: 1\nextends: v7\n" + body


def delta(body: str = "") -> str:
    return "schema_version: 1\nextends: delta-pp\n" + body


def show(name: str = "bad") -> list[str]:
    return ["show", name]


def build_print(name: str = "bad") -> list[str]:
    return ["build", name, "--only", "print", "--no-preview", "-q", "--out", "out"]


MAT = "{name: Evil, density_g_cm3: 1.2, modulus_mpa: 10, flow_mm3_s: 1, color: [1, 1, 1, 1]}"
BOMB = "a: &a [x, x, x, x, x, x, x, x, x]\n" + "".join(
    f"{chr(98 + i)}: &{chr(98 + i)} [*{chr(97 + i)}, *{chr(97 + i)}, *{chr(97 + i)}, *{chr(97 + i)}, "
    f"*{chr(97 + i)}, *{chr(97 + i)}, *{chr(97 + i)}, *{chr(97 + i)}, *{chr(97 + i)}]\n" for i in range(9))
FIX = "fix:"
SPACE = (REPO / "params" / "space-table7.1.yaml").read_text()


def _chain(n: int) -> dict:
    files = {f"params/c{i}.yaml": f"schema_version: 1\nextends: c{i + 1}\n" for i in range(n)}
    files[f"params/c{n}.yaml"] = hand()
    return files


CASES = [
    # --- YAML syntax, through every loader ---
    Case("unclosed-bracket", show(), 2, ["bad.yaml:", "malformed YAML", FIX],
         {"params/bad.yaml": hand("palm:\n  width_mm: [90\n")}),
    Case("tab-indent", build_print(), 2, ["bad.yaml", "malformed YAML", FIX],
         {"params/bad.yaml": hand("palm:\n\twidth_mm: 90\n")}),
    Case("duplicate-key", show(), 2, ["palm.width_mm", "duplicate key", FIX],
         {"params/bad.yaml": hand("palm:\n  width_mm: 90\n  width_mm: 91\n")}),
    Case("empty-file", show(), 2, ["bad.yaml", "empty", FIX], {"params/bad.yaml": ""}),
    Case("only-comments", build_print(), 2, ["bad.yaml", "empty", FIX], {"params/bad.yaml": "# nothing\n"}),
    Case("top-level-list", show(), 2, ["bad.yaml", "top level must be a mapping", FIX],
         {"params/bad.yaml": "- 1\n- 2\n"}),
    Case("top-level-scalar", ["diff", "v7", "bad"], 2, ["bad.yaml", "mapping", FIX], {"params/bad.yaml": "42\n"}),
    Case("alias-bomb", show(), 2, ["bad.yaml", "aliases", FIX], {"params/bad.yaml": BOMB}),
    Case("alias-bomb-list", ["list"], 0, ["bad", "invalid"], {"params/bad.yaml": BOMB}),
    Case("merge-key", build_print(), 2, ["aliases", FIX],
         {"params/bad.yaml": hand("base: &b {width_mm: 90}\npalm:\n  <<: *b\n")}),
    Case("deep-nesting", show(), 2, ["nested more than", FIX],
         {"params/bad.yaml": "schema_version: 1\nx: " + "[" * 100 + "]" * 100 + "\n"}),
    Case("deeper-nesting", show(), 2, ["nested more than", FIX],
         {"params/bad.yaml": "schema_version: 1\nx: " + "{a: " * 20000 + "}" * 20000 + "\n"}),
    Case("huge-file", show(), 2, ["larger than", FIX],
         {"params/bad.yaml": hand("description: x\n" + "# padding padding padding\n" * 400_000)}),
    Case("many-values", show(), 2, ["more than", "values", FIX],
         {"params/bad.yaml": hand("".join(f"k{i}: {i}\n" for i in range(15_000)))}),
    Case("python-tag", show(), 2, ["malformed YAML", FIX],
         {"params/bad.yaml": hand("description: !!python/object/apply:os.system ['touch pwned']\n")}),
    Case("custom-tag", show(), 2, ["malformed YAML", FIX], {"params/bad.yaml": hand("palm: !thing {width_mm: 90}\n")}),
    Case("complex-key", show(), 2, ["a key must be a plain name", FIX], {"params/bad.yaml": hand("? [a, b]\n: 1\n")}),
    Case("long-key", show(), 2, ["unknown key", "kkk...", FIX], {"params/bad.yaml": hand("k" * 1000 + ": 1\n")}),
    Case("longer-key", show(), 2, ["malformed YAML", FIX], {"params/bad.yaml": hand("k" * 20_000 + ": 1\n")}),
    Case("thousands-of-problems", show(), 2, ["problems in the parameters", "more problems not shown"],
         {"params/bad.yaml": hand("".join(f"unknown_{i}: {i}\n" for i in range(3000)))}),
    # --- encodings ---
    Case("latin-1", show(), 2, ["bad.yaml:3", "not UTF-8", "0xE9", FIX],
         {"params/bad.yaml": hand("description: caf\xe9\n").encode("latin-1")}),
    Case("utf-16-bom", build_print(), 2, ["UTF-16", FIX], {"params/bad.yaml": hand().encode("utf-16")}),
    Case("utf-16-no-bom", show(), 2, ["UTF-16", FIX], {"params/bad.yaml": hand().encode("utf-16-le")}),
    Case("utf-32", show(), 2, ["UTF-32", FIX], {"params/bad.yaml": hand().encode("utf-32")}),
    Case("binary", show(), 2, ["binary", FIX], {"params/bad.yaml": bytes(range(256)) * 8}),
    Case("binary-in-params-list", ["list"], 0, ["bad", "invalid", "v7"],
         {"params/bad.yaml": b"\x7fELF\x02\x01\x00\x00"}),
    Case("utf-8-bom-ok", show(), 0, ["DASH v7"], {"params/bad.yaml": "\ufeff" + hand()}),
    Case("control-char", show(), 2, ["description", "control characters", FIX],
         {"params/bad.yaml": hand('description: "bell\\a here"\n')}),
    Case("long-text", show(), 2, ["description", "at most 300 characters", FIX],
         {"params/bad.yaml": hand("description: " + "x" * 5000 + "\n")}),
    # --- numbers: finite, two-sided ranges, units ---
    Case("nan", build_print(), 2, ["palm.width_mm", "finite", FIX],
         {"params/bad.yaml": hand("palm: {width_mm: .nan}\n")}),
    Case("inf-named-right", show(), 2, ["thumb.inset_mm", "finite", FIX],
         {"params/bad.yaml": hand("thumb: {inset_mm: .inf}\n")}, forbid=("palm.thickness_mm",)),
    Case("minus-inf", show(), 2, ["finger.width_mm", "finite", FIX],
         {"params/bad.yaml": hand("finger: {width_mm: -.inf}\n")}),
    Case("nan-as-text", show(), 2, ["sim.timestep_s", "finite", FIX],
         {"params/bad.yaml": hand("sim: {timestep_s: nan}\n")}),
    Case("1e308-out-of-range", show(), 2, ["palm.thickness_mm", "between 10 and 80 mm", FIX],
         {"params/bad.yaml": hand("palm: {thickness_mm: 1e308}\n")}, forbid=("must be a number",)),
    Case("1e-06-accepted", show(), 0, ["armature_kgm2: 1e-06"],
         {"params/bad.yaml": hand("sim: {armature_kgm2: 1e-06}\n")}),
    Case("huge-integer", show(), 2, ["rigid.pulley.width_mm", FIX],
         {"params/bad.yaml": hand("rigid: {pulley: {width_mm: " + "9" * 400 + "}}\n")}),
    Case("bool-for-number", show(), 2, ["palm.width_mm", "must be a number", FIX],
         {"params/bad.yaml": hand("palm: {width_mm: true}\n")}),
    Case("leg-length-in-cm", ["delta", "ik", "bad", "0", "0", "60"], 2,
         ["kinematics.leg_length_mm", "between 10 and 500 mm", FIX],
         {"params/bad.yaml": delta("kinematics: {leg_length_mm: 4.8}\n")}),
    Case("leg-length-with-unit", show(), 2, ["kinematics.leg_length_mm", "4.8 cm is 48 mm", "write 48"],
         {"params/bad.yaml": delta("kinematics: {leg_length_mm: 4.8 cm}\n")}),
    Case("width-with-mm", build_print(), 2, ["palm.width_mm", "write 92"],
         {"params/bad.yaml": hand("palm: {width_mm: 92mm}\n")}),
    Case("motor-size-zero", build_print(), 2, ["rigid.motor.size_mm", "between 5 and 200 mm", FIX],
         {"params/bad.yaml": hand("rigid: {motor: {size_mm: [0, 34, 26]}}\n")}),
    Case("motor-size-negative", ["metrics", "bad"], 2, ["rigid.motor.size_mm", "item 2", FIX],
         {"params/bad.yaml": hand("rigid: {motor: {size_mm: [20, -34, 26]}}\n")}),
    Case("usable-over-stroke", show(), 2, ["actuator.usable_mm", "cannot exceed the stroke", FIX],
         {"params/bad.yaml": delta("actuator: {usable_mm: 80}\n")}),
    Case("hinge-thicker-than-beam", build_print(), 2, ["leg.hinge_thickness_mm", "thinner than the beam", FIX],
         {"params/bad.yaml": delta("leg: {hinge_thickness_mm: 3}\n")}),
    Case("crease-wider-than-phalanx", show(), 2, ["finger.dip_crease.width_mm", "narrower", FIX],
         {"params/bad.yaml": hand("finger: {dip_crease: {width_mm: 30}}\n")}),
    Case("finger-wider-than-palm", show(), 2, ["fingers.if.position_mm", "make the palm", FIX],
         {"params/bad.yaml": hand("design_space: none\npalm: {width_mm: 40}\nfinger: {width_mm: 50}\n")},
         forbid=("at most -",)),
    Case("mapping-as-number", show(), 2, ["palm", "must be a mapping", FIX], {"params/bad.yaml": hand("palm: 3\n")}),
    Case("list-wrong-length", show(), 2, ["fingers.if.position_mm", "list of 2", FIX],
         {"params/bad.yaml": hand("fingers: {if: {position_mm: [1, 2, 3]}}\n")}),
    Case("unknown-enum", show(), 2, ["thumb.placement", "bottom_corner", FIX],
         {"params/bad.yaml": hand("thumb: {placement: top}\n")}),
    Case("unknown-fingertip", build_print(), 2, ["finger.fingertip.shape", "one of", FIX],
         {"params/bad.yaml": hand("finger: {fingertip: {shape: pointy}}\n")}),
    Case("three-deltas", show(), 2, ["gripper.deltas", "between 1 and 2", FIX],
         {"params/bad.yaml": delta("gripper: {deltas: 3}\n")}),
    Case("fractional-perimeters", show(), 2, ["print.perimeters", "whole number", FIX],
         {"params/bad.yaml": hand("print: {perimeters: 2.5}\n")}),
    Case("colour-out-of-range", show(), 2, ["materials.pla.color", "item 1", "between 0 and 1", FIX],
         {"params/bad.yaml": hand("materials: {pla: {color: [2, 0, 0, 1]}}\n")}),
    Case("coupon-sweep-too-big", show(), 2, ["sweep", "at most 200 coupons", FIX],
         {"params/bad.yaml": "schema_version: 1\nextends: parallelogram-coupons\nsweep:\n  beam_thickness_mm: ["
          + ", ".join(str(2 + i / 10) for i in range(30)) + "]\n  hinge_thickness_mm: ["
          + ", ".join(str(0.3 + i / 100) for i in range(30)) + "]\n"}),
    Case("sweep-list-too-long", show(), 2, ["sweep.beam_thickness_mm", "at most 32 items", FIX],
         {"params/bad.yaml": "schema_version: 1\nextends: parallelogram-coupons\nsweep:\n  beam_thickness_mm: ["
          + ", ".join("3" for _ in range(5000)) + "]\n"}),
    # --- names are names, not paths ---
    Case("material-key-dotdot", build_print(), 2, ["materials", "a name must be", FIX],
         {"params/bad.yaml": hand(f"materials:\n  ../../../escaped: {MAT}\nrigid_material: ../../../escaped\n")}),
    Case("material-key-absolute", build_print(), 2, ["a name must be", FIX],
         {"params/bad.yaml": hand(f"materials:\n  /tmp/dashcad-escaped: {MAT}\n"
                                  "soft_material: /tmp/dashcad-escaped\n")}),
    Case("printer-key-path", build_print(), 2, ["printers", "a name must be", FIX],
         {"params/bad.yaml": hand("printers:\n  ../p: {name: P, build_volume_mm: [300, 300, 300], min_line_mm: 0.3}\n"
                                  "print: {printer: ../p}\n")}),
    Case("material-name-quote", build_print(), 2, ["materials.pla.name", "display text", FIX],
         {"params/bad.yaml": hand('materials: {pla: {name: "PLA \\"Pro\\""}}\n')}),
    Case("material-name-markup", show(), 2, ["materials.pla.name", "display text", FIX],
         {"params/bad.yaml": hand("materials: {pla: {name: '<b>PLA</b> & co'}}\n")}),
    Case("design-named-dotdot", ["build", "params/..yaml", "--only", "print", "-q", "--out", "out"], 2,
         ["..yaml", "unusable design file name", FIX], {"params/..yaml": hand()}),
    Case("design-named-hidden", ["show", "params/.hidden.yaml"], 2, ["unusable design file name", FIX],
         {"params/.hidden.yaml": hand()}),
    Case("extends-dotdot", show(), 2, ["extends", "must exist", FIX],
         {"params/bad.yaml": "schema_version: 1\nextends: ../../../../../../etc/passwd\n"}),
    Case("extends-absolute", build_print(), 2, ["extends", "must exist", FIX],
         {"params/bad.yaml": "schema_version: 1\nextends: /etc/hostname\n"}),
    Case("extends-long", show(), 2, ["extends", "names one design", FIX],
         {"params/bad.yaml": "schema_version: 1\nextends: " + "v" * 5000 + "\n"}),
    Case("extends-number", show(), 2, ["extends", "names one design", FIX],
         {"params/bad.yaml": "schema_version: 1\nextends: 5\n"}),
    Case("extends-deep-chain", show("c0"), 2, ["at most 32 files deep", FIX], _chain(1200)),
    Case("extends-circular", show("a"), 2, ["circular", "a -> b -> a", FIX],
         {"params/a.yaml": "schema_version: 1\nextends: b\n", "params/b.yaml": "schema_version: 1\nextends: a\n"}),
    Case("symlink-out-of-params", show(), 2, ["symbolic link", "outside its folder", FIX],
         {"elsewhere/secret.yaml": hand(), "params/bad.yaml": Link("elsewhere/secret.yaml")}),
    Case("symlink-to-etc", build_print(), 2, ["symbolic link", "/etc/passwd", FIX],
         {"params/bad.yaml": Link("/etc/passwd")}),
    Case("extends-symlink-out", show(), 2, ["extends", "symbolic link", FIX],
         {"elsewhere/base.yaml": hand(), "params/base.yaml": Link("elsewhere/base.yaml"),
          "params/bad.yaml": "schema_version: 1\nextends: base\n"}),
    Case("dangling-symlink-list", ["list"], 0, ["v7"], {"params/dangling.yaml": Link("nowhere/gone.yaml")}),
    Case("symlink-loop", show("loop"), 2, ["loop", FIX], {"params/loop.yaml": Link("params/loop.yaml")}),
    Case("design-is-a-folder", show("dir"), 2, ["dir", FIX], {"params/dir.yaml/x": "1\n"}),
    # --- command-line values ---
    Case("ik-negative-args", ["delta", "ik", "delta-pp", "-5", "3", "58"], 0, ["."]),
    Case("ik-negative-json", ["delta", "ik", "delta-pp", "-5", "-3.5", "58", "--json"], 0, ["actuators_mm"]),
    Case("ik-nan", ["delta", "ik", "delta-pp", "nan", "3", "58"], 2, ["X", "not a finite number"]),
    Case("step-zero", ["delta", "workspace", "delta-pp", "--step", "0"], 2, ["--step", "at least 0.05"]),
    Case("step-negative", ["delta", "workspace", "delta-pp", "--step", "-1"], 2, ["--step", "out of range"]),
    Case("step-nan", ["delta", "workspace", "delta-pp", "--step", "nan"], 2, ["--step", "not a finite number"]),
    Case("step-1e308", ["delta", "workspace", "delta-pp", "--step", "1e308"], 2, ["--step", "at most 50"]),
    Case("step-too-fine", ["delta", "workspace", "delta-pp", "--step", "0.2"], 2, ["points", "use --step"]),
    Case("k-nan", ["delta", "workspace", "delta-pp", "--k", "nan"], 2, ["--k", "not a finite number"]),
    Case("k-too-large", ["delta", "fk", "delta-pp", "20", "20", "20", "--k", "100"], 2, ["--k 100", "at most", FIX]),
    Case("k-negative", ["delta", "ik", "delta-pp", "5", "3", "58", "--k", "-5"], 2, ["--k", "out of range"]),
    Case("kstudy-k-inf", ["delta", "kstudy", "delta-pp", "--k", "inf"], 2, ["--k", "not a finite number"]),
    Case("fk-out-of-travel", ["delta", "fk", "delta-pp", "-20", "20", "20"], 2, ["outside its usable travel", FIX]),
    Case("delta-cmd-on-hand", ["delta", "ik", "v7", "0", "0", "50"], 2, ["not a delta", FIX]),
    Case("render-azimuth-nan", ["render", "delta-pp", "--azimuth", "nan", "-o", "out/r.png"], 2,
         ["--azimuth", "not a finite number"]),
    Case("render-elevation-range", ["render", "delta-pp", "--elevation", "200", "-o", "out/r.png"], 2,
         ["--elevation", "at most 90"]),
    Case("render-to-folder", ["render", "delta-pp", "-o", "out/pic.png"], 2, ["is a folder", FIX],
         {"out/pic.png/keep": "x"}),
    Case("render-not-png", ["render", "delta-pp", "-o", "out/pic.jpg"], 2, [".png", FIX]),
    Case("diff-png-folder", ["diff", "v6", "v7", "--png", "out/d.png"], 2, ["is a folder", FIX], {"out/d.png/x": "x"}),
    Case("diff-png-missing-folder", ["diff", "v6", "v7", "--png", "out/nowhere/d.png"], 2, ["does not exist", FIX]),
    Case("diff-png-under-a-file", ["diff", "v6", "v7", "--png", "out/afile/d.png"], 2, ["is a file", FIX],
         {"out/afile": "x"}),
    Case("new-with-suffix", ["new", "x.yaml", "--from", "v7"], 0, ["created params/x.yaml"], writes=("params/x.yaml",)),
    Case("new-dotdot", ["new", "../evil", "--from", "v7"], 2, ["not a usable design name", FIX]),
    Case("new-slash", ["new", "a/b", "--from", "v7"], 2, ["not a usable design name", FIX]),
    Case("build-out-proc", ["build", "v7", "--only", "print", "-q", "--out", "/proc/dashcad-x"], 1,
         ["cannot write", FIX]),
    Case("build-out-under-file", ["build", "v7", "--only", "print", "-q", "--out", "out/afile/o"], 1,
         ["not a folder", FIX], {"out/afile": "x"}),
    Case("build-out-in-the-way", ["build", "v7", "--only", "print", "-q", "--out", "out"], 1,
         ["is in the way", FIX], {"out/v7/mine.txt": "my notes"}),
    Case("build-jobs-zero", ["build", "v7", "-j", "0"], 2, ["-j", "range"]),
    Case("build-etc-passwd", ["build", "/etc/passwd", "--only", "print", "-q", "--out", "out"], 2,
         ["passwd", FIX]),
    Case("build-long-name", ["build", "x" * 5000], 2, ["design", FIX]),
    Case("metrics-of-delta", ["metrics", "delta-pp"], 2, ["no design metrics", FIX]),
    Case("render-coupons", ["render", "parallelogram-coupons"], 2, ["no assembled model", FIX]),
    Case("unknown-design", ["show", "v77"], 2, ["did you mean", FIX]),
    # --- calibration data and its commands ---
    Case("synth-too-many-rows", ["calibrate", "synth", "v7", "--rows", "10000000", "--noise", "0.01"], 2,
         ["--rows", "20000"]),
    Case("synth-noise-nan", ["calibrate", "synth", "v7", "--rows", "5", "--noise", "nan"], 2, ["--noise", FIX]),
    Case("fit-binary-data", ["calibrate", "fit", "v7", "data.csv"], 2, ["data.csv", "not UTF-8", FIX],
         {"data.csv": bytes(range(256)) * 4}),
    Case("fit-nan-data", ["calibrate", "fit", "v7", "data.csv"], 2, ["data.csv", "line 2", "NaN"],
         {"data.csv": "finger,mcp_side,mcp_fwd,pip,dip,motor0,motor1,motor2\nif,nan,0,0,0,0,0,0\n"}),
    Case("fit-png-folder", ["calibrate", "fit", "v7", "data.csv", "--png", "out/p.png"], 2, ["is a folder", FIX],
         {"data.csv": "finger,mcp_side,mcp_fwd,pip,dip,motor0,motor1,motor2\n", "out/p.png/x": "x"}),
    Case("apply-wrong-columns", ["calibrate", "apply", "v7", "data.csv"], 2, ["data.csv", "not a column"],
         {"data.csv": "finger,motor0,motor1,motor2\nif,0,0,0\n"}),
    Case("delta-data-latin-1", ["calibrate", "delta", "delta-pp", "data.csv"], 2, ["data.csv"],
         {"data.csv": "h1,h2,h3,x,y,z\n1,2,3,4,5,caf\xe9\n".encode("latin-1")}),
    Case("export-ros-name-path", ["export", "ros", "v7", "--name", "../../evil", "--out", "out/ros"], 2,
         ["not a ROS package name", FIX]),
    Case("export-ros-out-proc", ["export", "ros", "v7", "--out", "/proc/dashcad-x", "--collision", "hull"], 1,
         ["cannot write", FIX]),
    Case("report-out-under-file", ["report", "v7", "--out", "out/afile/o"], 1, ["not a folder", FIX],
         {"out/afile": "x"}),
    Case("synth-output-under-a-file", ["calibrate", "synth", "v7", "--rows", "5", "--noise", "0.01", "-o",
                                       "out/afile/x.csv"], 1, ["not a folder", FIX], {"out/afile": "x"},
         forbid=("--out",)),  # synth has -o, not --out: the fix must not send the user to an option it lacks
    Case("export-urdf-output-under-a-file", ["export", "urdf", "v7", "--collision", "hull", "-o", "out/afile/x.urdf"],
         2, ["afile", "is a file, not a folder", FIX], {"out/afile": "x"}, forbid=("--out DIR",)),
    Case("synth-on-coupons", ["calibrate", "synth", "parallelogram-coupons", "--rows", "5", "--noise", "0.01"], 2,
         ["nothing to calibrate", FIX]),
    Case("params-not-a-folder", ["--params", "pfile", "list"], 2, ["--params"], {"pfile": "x"}, params=False),
    # --- design spaces, search options, big or odd data ---
    Case("space-huge-bounds", ["sample", "-n", "2", "--space", "sp.yaml", "--out", "out/d"], 2,
         ["sp.yaml", "palm.width_mm.min", "within", FIX],
         {"sp.yaml": SPACE.replace("min: 69, max: 99", "min: -1e308, max: 1e308")}),
    Case("space-key-the-base-lacks", ["sample", "-n", "2", "--space", "sp.yaml", "--out", "out/d"], 2,
         ["position_mm[7]", "nosuch_mm", "v5 has no", FIX],
         {"sp.yaml": SPACE.replace("fingers.if.position_mm[0]", "fingers.if.position_mm[7]")
          .replace("finger.distal_length_mm", "finger.nosuch_mm")}),
    Case("space-parameters-a-list", ["sample", "-n", "2", "--space", "sp.yaml", "--out", "out/d"], 2,
         ["sp.yaml", "parameters", FIX],
         {"sp.yaml": "schema_version: 1\nkind: design_space\nbase: v5\nparameters: [1, 2]\n"}),
    Case("interpolate-step-nan", ["interpolate", "v5", "v7", "--step", "nan", "--out", "out/d"], 2,
         ["--step", "not a finite number"]),
    Case("evolve-threshold-inf", ["evolve", "--threshold", "inf", "--iterations", "1", "--out", "out/e"], 2,
         ["--threshold", "not a finite number"]),
    Case("watch-interval-nan", ["build", "v7", "--watch", "--interval", "nan"], 2, ["--interval", "not a finite"]),
    Case("apply-coupling-nan", ["calibrate", "apply", "v7", "--inverse", "--coupling", "nan", "data.csv"], 2,
         ["--coupling", "not a finite number"], {"data.csv": "finger,motor0,motor1,motor2\nif,0,0,0\n"}),
    Case("fit-field-too-long", ["calibrate", "fit", "v7", "data.csv"], 2, ["data.csv", "line 2", "not CSV", FIX],
         {"data.csv": "finger,mcp_side,mcp_fwd,pip,dip,motor0,motor1,motor2\nif," + "9" * 200_000 + ",0,0,0,0,0,0\n"}),
    Case("fit-data-too-big", ["calibrate", "fit", "v7", "data.csv"], 2, ["data.csv", "larger than 16 MiB", FIX],
         {"data.csv": "finger,mcp_side,mcp_fwd,pip,dip,motor0,motor1,motor2\n" + "if,0,0,0,0,0,0,0\n" * 1_100_000}),
    Case("sample-prefix-a-path", ["sample", "-n", "1", "--prefix", "a/b", "--out", "out/d"], 2,
         ["--prefix", "not one file name"]),
    Case("build-a-device", ["build", "/dev/null"], 2, ["/dev/null", "not a regular file", FIX], params=False),
    Case("evaluate-json-in-proc", ["evaluate", "v7", "--json", "/proc/dashcad-x.json"], 1, ["cannot write", FIX]),
    Case("sample-file-is-a-folder", ["sample", "-n", "2", "--seed", "0", "--out", "out/d"], 1,
         ["cannot write", "out/d/space-table7.1-lhs-n2-s0-00044.yaml", "folder of that name", FIX],
         {"out/d/space-table7.1-lhs-n2-s0-00044.yaml/x": "x"}),
]


# ----------------------------------------------------------------------------- the sandbox

def make_sandbox(root: Path, case: Case) -> Path:
    box = root / "world" / "home" / "box"
    (box / "out").mkdir(parents=True)
    shutil.copytree(REPO / "params", box / "params")
    shutil.copytree(REPO / "templates", box / "templates")
    for rel, content in case.files.items():
        p = box / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        if isinstance(content, Link):
            target = Path(content.target)
            os.symlink(target if target.is_absolute() else box / target, p)
        elif isinstance(content, bytes):
            p.write_bytes(content)
        else:
            p.write_text(content, encoding="utf-8")
    return box


def snapshot(root: Path, skip: tuple[Path, ...]) -> dict[str, tuple]:
    """Every path under root (but not under ``skip``) with its size and mtime."""
    out = {}
    for dirpath, dirnames, filenames in os.walk(root):
        d = Path(dirpath)
        dirnames[:] = [n for n in dirnames if d / n not in skip]
        for n in filenames:
            st = os.lstat(d / n)
            out[str((d / n).relative_to(root))] = (st.st_size, st.st_mtime_ns, st.st_mode)
        for n in dirnames:
            out[str((d / n).relative_to(root))] = ("folder",)
    return out


def run_corpus(cases: list[Case], tmp: Path) -> list[dict]:
    jobs, boxes = [], []
    for i, case in enumerate(cases):
        box = make_sandbox(tmp / f"c{i:03d}", case)
        boxes.append(box)
        argv = (["--params", "params"] if case.params else []) + case.argv
        jobs.append({"id": case.id, "cwd": str(box), "argv": argv, "log": str(tmp / f"c{i:03d}" / "log"),
                     "env": {"DASHCAD_CACHE": str(box / "cache"), "DASHCAD_PARAMS": ""}})
    worlds = [b.parents[1] for b in boxes]
    before = [snapshot(w, (b / "out", b / "cache")) for w, b in zip(worlds, boxes, strict=True)]
    results = run_jobs(jobs, tmp)
    for r, w, b, snap, case in zip(results, worlds, boxes, before, cases, strict=True):
        after = snapshot(w, (b / "out", b / "cache"))
        allowed = {str((b / p).relative_to(w)) for p in case.writes}
        r["changed"] = sorted(k for k in set(snap) | set(after) if snap.get(k) != after.get(k) and k not in allowed)
    return results


def run_jobs(jobs: list[dict], tmp: Path, name: str = "jobs") -> list[dict]:
    """Run dashcad command lines, each in a forked child of one helper process. A job is
    {"id", "cwd", "argv", "log" (path prefix for its output), "env" ({name: value, "" unsets})};
    a result holds the exit code (negative: killed by that signal), seconds, peak memory,
    the child's pid and its output."""
    (tmp / f"{name}.json").write_text(json.dumps(jobs))
    subprocess.run([sys.executable, __file__, str(tmp / f"{name}.json"), str(tmp / f"{name}-results.json")],
                   check=True, env=dict(os.environ, MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl")), timeout=900)
    return json.loads((tmp / f"{name}-results.json").read_text())


def test_the_corpus_has_at_least_60_inputs():
    assert len(CASES) >= 60 and len({c.id for c in CASES}) == len(CASES)


def test_hostile_inputs_fail_clearly_and_safely(tmp_path):
    results = run_corpus(CASES, tmp_path)
    bad = []
    for case, r in zip(CASES, results, strict=True):
        text = r["stdout"] + r["stderr"]
        problems = []
        if r["code"] != case.code:
            problems.append(f"exit code {r['code']}, expected {case.code}")
        problems += [f"missing {w!r}" for w in case.words if w not in text]
        problems += [f"holds {w!r}" for w in case.forbid if w in text]
        if "Traceback" in text:
            problems.append("traceback")
        if r["seconds"] > TIME_LIMIT_S:
            problems.append(f"took {r['seconds']:.1f} s")
        if r["maxrss_mb"] > MEMORY_LIMIT_MB:
            problems.append(f"used {r['maxrss_mb']:.0f} MB")
        if r["changed"]:
            problems.append(f"wrote outside the output folder: {r['changed'][:5]}")
        if len(r["stderr"]) > 20_000:
            problems.append(f"{len(r['stderr'])} characters of error output")
        if problems:
            bad.append(f"{case.id}: {'; '.join(problems)}\n    {r['stderr'][-600:]}")
    slowest = max(results, key=lambda r: r["seconds"])
    biggest = max(results, key=lambda r: r["maxrss_mb"])
    print(f"\n{len(CASES)} hostile inputs; slowest {slowest['id']} {slowest['seconds']:.2f} s; "
          f"largest {biggest['id']} {biggest['maxrss_mb']:.0f} MB")
    assert not bad, "\n".join(bad)
    assert not list(Path("/tmp").glob("dashcad-escaped*"))  # an absolute material key: /tmp/dashcad-escaped-1.3mf


# ----------------------------------------------------------------------------- the runner

def _serve(cases_path: str, results_path: str) -> None:
    """Run every case in a forked child of one process that imported dashcad once."""
    import resource

    import dashcad.cli
    import dashcad.families  # noqa: F401 - imported before forking
    results = []
    for job in json.loads(Path(cases_path).read_text()):
        out, err = Path(job["log"] + ".out"), Path(job["log"] + ".err")
        t0 = time.perf_counter()
        pid = os.fork()
        if pid == 0:  # the child: one dashcad command
            try:
                os.chdir(job["cwd"])
                for k, v in job["env"].items():
                    if v:
                        os.environ[k] = v
                    else:
                        os.environ.pop(k, None)
                fo, fe = os.open(out, os.O_WRONLY | os.O_CREAT, 0o644), os.open(err, os.O_WRONLY | os.O_CREAT, 0o644)
                os.dup2(fo, 1)
                os.dup2(fe, 2)
                _limit_memory(resource)
                sys.argv = ["dashcad", *job["argv"]]
                dashcad.cli.main()
                code = 0
            except SystemExit as e:
                code = e.code if isinstance(e.code, int) else (0 if e.code is None else 1)
            except BaseException:  # noqa: BLE001 - reported as exit code 99 with its traceback
                import traceback
                traceback.print_exc()
                code = 99
            sys.stdout.flush()
            sys.stderr.flush()
            os._exit(code)
        code, usage, timed_out = _wait(pid, TIME_LIMIT_S * 3)
        results.append({"id": job["id"], "code": code, "seconds": time.perf_counter() - t0, "pid": pid,
                        "maxrss_mb": usage.ru_maxrss / 1024 if usage else 0.0, "timed_out": timed_out,
                        "stdout": out.read_text(errors="replace"), "stderr": err.read_text(errors="replace")})
        out.unlink()
        err.unlink()
    Path(results_path).write_text(json.dumps(results))


def _limit_memory(resource) -> None:
    """An address-space limit of what is mapped now plus the memory budget."""
    with open("/proc/self/statm") as f:
        pages = int(f.read().split()[0])
    limit = pages * os.sysconf("SC_PAGE_SIZE") + MEMORY_LIMIT_MB * 1024 * 1024
    resource.setrlimit(resource.RLIMIT_AS, (limit, limit))


def _wait(pid: int, limit_s: float):
    deadline = time.monotonic() + limit_s
    while True:
        done, status, usage = os.wait4(pid, os.WNOHANG)
        if done:
            return os.waitstatus_to_exitcode(status), usage, False
        if time.monotonic() > deadline:
            os.kill(pid, 9)
            _, status, usage = os.wait4(pid, 0)
            return os.waitstatus_to_exitcode(status), usage, True
        time.sleep(0.002)


if __name__ == "__main__":
    sys.path.insert(0, str(REPO))
    _serve(sys.argv[1], sys.argv[2])
