#!/usr/bin/env bash
# The viewer in a real browser, and the glTF files against the Khronos validator.
#
#   scripts/suites/browser.sh          # the checks (pages and .glb files under target/browser)
#   scripts/suites/browser.sh --docs   # also refresh the screenshots in docs/img/
#
# Needs Debian's chromium (installed with apt-get when missing and run as root) and npm's
# gltf-validator (installed under target/npm). Generates pages for a shipped assembly, a case
# robot with STL/OBJ meshes, a plan and a sweep; loads each in headless Chromium over the
# DevTools pipe (scripts/suites/browser/check.mjs) and checks: no JavaScript error, CSP
# violation or request leaving the page, the links and solutions the page reports drawing, a
# screenshot that is not blank, two solutions that look different, a colliding pair drawn
# red; and that damaged copies of good pages and .glb files fail those checks (an injected
# request, a script error, a hidden canvas, a truncated binary chunk). Prints a pass/FAIL
# line per check and `N passed, M failed`; exits 0 when all pass, 77 (last line
# `not run: WHY`) when a registry is out of reach, 1 on a failure.
set -euo pipefail
cd "$(dirname "$0")/../.."
REPO=$(pwd)
OUT=$REPO/target/browser
NPM=$REPO/target/npm
HERE=$REPO/scripts/suites/browser
docs=0
[ "${1:-}" = --docs ] && docs=1
mkdir -p "$OUT"

not_run() { echo "not run: $*"; exit 77; }

# need_deb COMMAND PACKAGE
need_deb() {
  command -v "$1" >/dev/null 2>&1 && return 0
  if [ "$(id -u)" != 0 ]; then
    echo "browser suite needs $1: run 'sudo apt-get install -y $2'" >&2
    exit 1
  fi
  echo "installing Debian package $2"
  export DEBIAN_FRONTEND=noninteractive
  timeout 300 apt-get update -qq || not_run "apt-get update failed: Debian's registry cannot be reached"
  timeout 900 apt-get install -y -qq "$2" >/dev/null || not_run "apt-get install -y $2 failed"
}
need_deb chromium chromium
need_deb node nodejs
need_deb npm npm

if [ ! -f "$NPM/node_modules/gltf-validator/package.json" ]; then
  echo "installing npm package gltf-validator into target/npm"
  mkdir -p "$NPM"
  npm_log=$(mktemp)
  if ! timeout 300 npm install --prefix "$NPM" --no-audit --no-fund --loglevel=error \
    gltf-validator@2.0.0-dev.3.10 >"$npm_log" 2>&1; then
    cat "$npm_log" >&2
    # say what npm said: an unreachable registry is "not run", anything else a failure
    if grep -qE 'ENOTFOUND|EAI_AGAIN|ECONNREFUSED|ECONNRESET|ETIMEDOUT|network' "$npm_log"; then
      rm -f "$npm_log"
      not_run "npm install gltf-validator failed: the npm registry cannot be reached"
    fi
    if grep -q 'ENOSPC' "$npm_log"; then
      echo "browser suite: npm install gltf-validator failed: no space left on the disk of $NPM" >&2
    else
      echo "browser suite: npm install gltf-validator failed (npm's message is above)" >&2
    fi
    rm -f "$npm_log"
    exit 1
  fi
  rm -f "$npm_log"
fi

# built as the Rust suite builds it (same features), so after that suite this is a no-op
cargo test --workspace --release --no-run --quiet
M=$REPO/target/release/modik
# robots and folders by paths relative to the checkout: the pages' titles name them
rm -rf "$OUT"/*.html "$OUT"/*.glb "$OUT"/*.json "$OUT/broken" "$OUT/sweep" "$OUT/ur5_meshes"

# json FILE EXPR: a value from a JSON file (node, so that no jq is needed)
json() { node -e "const d = JSON.parse(require('fs').readFileSync(process.argv[1], 'utf8')); console.log(eval(process.argv[2]))" "$1" "$2"; }
# links in a URDF: every link of a serial chain is drawn or listed
urdf_links() { grep -c '<link name=' "$1"; }

# 1. a shipped assembly: a reachable pose (FK of a joint vector), every solution, checked for
#    collisions
ASM=assemblies/puma_like.ron
"$M" assemble "$ASM" -o "$OUT/assembly.urdf" --force 2>/dev/null
"$M" fk "$ASM" --q 0.3,-0.5,0.8,0.4,0.6,-0.2 --format json > "$OUT/assembly_fk.json"
printf '{"poses": [{"matrix": %s}]}\n' "$(json "$OUT/assembly_fk.json" 'JSON.stringify(d.matrix)')" > "$OUT/assembly_targets.json"
"$M" solve "$ASM" --targets "$OUT/assembly_targets.json" --collision --acm-samples 2000 \
  --out "$OUT/assembly_results.json" --html "$OUT/assembly.html" --gltf "$OUT/assembly.glb" --force >/dev/null
asm_solutions=$(json "$OUT/assembly_results.json" 'd.poses[0].solutions.length')
asm_links=$(urdf_links "$OUT/assembly.urdf")

# 2. a robot with STL and OBJ meshes and a visual it cannot read: one free, one colliding pose
ARM=tests/data/viewer/mesh_arm/urdf/mesh_arm.urdf
"$M" view "$ARM" --q 0.5,-0.3,0.8 --q 0,1.2,0 --collision -o "$OUT/mesh_arm.html" --gltf "$OUT/mesh_arm.glb" --force 2>/dev/null

# 3. the UR5 and the general 6R at their pose with the most solutions (measured)
for case in ur5 gen6r; do
  node -e "
    const d = JSON.parse(require('fs').readFileSync('$REPO/tests/data/cases/$case/cases.json', 'utf8'));
    const best = d.poses.reduce((a, b) => (b.solutions.length > a.solutions.length ? b : a));
    console.log(JSON.stringify({poses: [{matrix: best.T}]}));" > "$OUT/${case}_targets.json"
  "$M" solve "tests/data/cases/$case/robot.urdf" --targets "$OUT/${case}_targets.json" \
    --out "$OUT/${case}_results.json" --html "$OUT/$case.html" --gltf "$OUT/$case.glb" --force >/dev/null 2>&1
done
# the UR5 with ~10 MB of tessellated STL visuals in place of its cylinders (meshes.mjs)
mesh_bytes=$(node "$HERE/meshes.mjs" "$REPO/tests/data/cases/ur5/robot.urdf" "$OUT/ur5_meshes")
"$M" solve "target/browser/ur5_meshes/robot.urdf" --targets "$OUT/ur5_targets.json" \
  --html "$OUT/ur5_meshes.html" --gltf "$OUT/ur5_meshes.glb" --force >/dev/null 2>&1
ur5_solutions=$(json "$OUT/ur5_results.json" 'd.poses[0].solutions.length')
gen6r_solutions=$(json "$OUT/gen6r_results.json" 'd.poses[0].solutions.length')
ur5_links=$(urdf_links "$REPO/tests/data/cases/ur5/robot.urdf")
gen6r_links=$(urdf_links "$REPO/tests/data/cases/gen6r/robot.urdf")
# a general 6R at a pose with 16 real solutions, the most a 6R has (measured)
G16=tests/data/robots/general_6r_16.urdf
"$M" solve "$G16" --targets tests/data/viewer/general_6r_16_pose.json \
  --out "$OUT/g16_results.json" --html "$OUT/g16.html" --gltf "$OUT/g16.glb" --force >/dev/null 2>&1
g16_links=$(urdf_links "$REPO/$G16")

# 4. a plan: the optimal and the worst path of the PUMA 560 through two points
PUMA=tests/data/cases/puma560/robot.urdf
"$M" plan "$PUMA" --targets "$REPO/examples/puma_two_points.json" --samples 40 \
  --out "$OUT/plan.json" --html "$OUT/plan.html" --gltf "$OUT/plan.glb" --force >/dev/null 2>&1
plan_end=$(json "$OUT/plan.json" 'd.segments.reduce((a, s) => a + s.duration, 0)')
puma_links=$(urdf_links "$PUMA")

# 5. a sweep of the first 100 assemblies of the shipped catalog over five reach positions,
#    its best 100 KCs exported and opened
"$M" sweep --targets "$REPO/crates/sweep/data/reach_positions.json" --catalog "$REPO/modules/wmrr.ron" \
  --inventory "$REPO/crates/sweep/data/arm3_inventory.ron" --limit 100 --top 100 --export-top 100 \
  --acm-samples 200 --out target/browser/sweep --html "$OUT/sweep.html" --force >/dev/null 2>&1
sweep_kcs=$(json "$OUT/sweep/manifest.json" 'Math.min(100, d.counts.kcs)')

# 6. a one-degree-redundant pose of the iiwa14: its self-motion families as curves
IIWA=tests/data/robots/iiwa14.urdf
"$M" fk "$IIWA" --q 0.3,0.5,-0.4,-1.2,0.6,0.9,0.2 --format json > "$OUT/iiwa_fk.json"
printf '{"poses": [{"matrix": %s}]}\n' "$(json "$OUT/iiwa_fk.json" 'JSON.stringify(d.matrix)')" > "$OUT/iiwa_targets.json"
"$M" solve "$IIWA" --targets "$OUT/iiwa_targets.json" --out "$OUT/iiwa_results.json" \
  --html "$OUT/iiwa.html" --force >/dev/null 2>&1
iiwa_families=$(json "$OUT/iiwa_results.json" 'd.poses[0].families.length')
iiwa_later=$(json "$OUT/iiwa_results.json" 'Math.min(d.poses[0].families.length - 1, 9)')
iiwa_later_first=$(json "$OUT/iiwa_results.json" "d.poses[0].families[$iiwa_later].first")

# 7. for the measurements: an empty WebGL 2 page (a context and one clear) in the same browser
cat > "$OUT/baseline.html" <<'PAGE'
<!DOCTYPE html><html><body><div id="status" data-ready="0"></div><canvas id="c"></canvas><script>
const gl = document.getElementById('c').getContext('webgl2');
gl.clearColor(1, 1, 1, 1); gl.clear(gl.COLOR_BUFFER_BIT);
const s = document.getElementById('status');
s.textContent = 'first_frame_ms=' + performance.now().toFixed(1) + ' errors=0'; s.dataset.ready = '1';
</script></body></html>
PAGE

# 8. damaged copies of good files: the checks must fail on them (see tamper.mjs)
mkdir -p "$OUT/broken"
node "$HERE/tamper.mjs" "$OUT/mesh_arm.html" "$OUT/mesh_arm.glb" "$OUT/broken"

# img NAME [VIEW]: with --docs, the screenshot of VIEW (default a) goes to docs/img/NAME.png
img() { [ "$docs" = 1 ] && printf ', "screenshot": {"view": "%s", "path": "%s"}' "${2:-a}" "$REPO/docs/img/$1.png" || true; }
cat > "$OUT/spec.json" <<EOF
{"chromium": "$(command -v chromium)", "measure": "$OUT/measured.json", "pages": [
 {"name": "assembly", "file": "$OUT/assembly.html", "views": {"a": "#solution=0", "b": "#solution=1", "g": "#solution=0&ghosts=1"},
  "expect": {"a": {"links": $asm_links, "solutions": $asm_solutions, "drawn_solutions": 1},
             "g": {"drawn_solutions": $asm_solutions}},
  "differ": ["a", "b"] $(img view-assembly)},
 {"name": "mesh arm", "file": "$OUT/mesh_arm.html", "views": {"a": "#solution=1", "b": "#solution=0"},
  "expect": {"a": {"links": 5, "drawn_links": 4, "solutions": 2, "colliding": 1}, "b": {"colliding": 0}},
  "differ": ["a", "b"], "red": {"hit": "a", "clear": "b"},
  "text": {"a": [["beam&lt;script&gt;", "a link named beam<script> is shown as text"],
                 ["hand.dae", "the unreadable visual is named in a note"]]} $(img view-collision)},
 {"name": "ur5", "file": "$OUT/ur5.html", "views": {"a": "#solution=0", "b": "#solution=1"},
  "expect": {"a": {"links": $ur5_links, "solutions": $ur5_solutions}}, "differ": ["a", "b"]},
 {"name": "ur5 meshes", "file": "$OUT/ur5_meshes.html", "mesh_bytes": $mesh_bytes, "views": {"a": "#solution=0", "b": "#solution=1"},
  "expect": {"a": {"links": $ur5_links, "solutions": $ur5_solutions}}, "differ": ["a", "b"]},
 {"name": "gen6r", "file": "$OUT/gen6r.html", "views": {"a": "#solution=0", "b": "#solution=3"},
  "expect": {"a": {"links": $gen6r_links, "solutions": $gen6r_solutions}}, "differ": ["a", "b"]},
 {"name": "general 6R, 16 solutions", "file": "$OUT/g16.html", "views": {"a": "#solution=0", "b": "#solution=15"},
  "expect": {"a": {"links": $g16_links, "solutions": 16}}, "differ": ["a", "b"]},
 {"name": "plan", "file": "$OUT/plan.html", "views": {"a": "#path=0&t=0", "b": "#path=0&t=$plan_end", "m": "#path=0&t=$(json "$OUT/plan.json" "$plan_end / 2")"},
  "expect": {"a": {"links": $puma_links, "plan_paths": 2, "plan_path": 0, "drawn_solutions": 1, "time": "0.000"}},
  "differ": ["a", "b"] $(img view-plan m)},
 {"name": "sweep", "file": "$OUT/sweep.html", "views": {"a": "#kc=0", "b": "#kc=1&point=2"},
  "expect": {"a": {"kcs": $sweep_kcs, "kc": 0, "drawn_solutions": 1}, "b": {"kc": 1}},
  "differ": ["a", "b"] $(img view-sweep)},
 {"name": "iiwa14 self-motion", "file": "$OUT/iiwa.html", "views": {"a": "#family=0", "b": "#family=$iiwa_later"},
  "expect": {"a": {"families": $iiwa_families, "family": 0, "solution": 0}, "b": {"family": $iiwa_later, "solution": $iiwa_later_first}},
  "differ": ["a", "b"] $(img view-families b)},
 {"name": "baseline: an empty WebGL 2 page", "file": "$OUT/baseline.html", "measure_only": true, "views": {"a": "", "b": "#again"}},
 {"name": "broken: an image from the network", "file": "$OUT/broken/csp.html", "broken": "Content.Security.Policy|Refused"},
 {"name": "broken: no policy, a request leaving the page", "file": "$OUT/broken/request.html", "broken": "request: http"},
 {"name": "broken: data the viewer cannot read", "file": "$OUT/broken/script.html", "broken": "exception: |error: "},
 {"name": "broken: the canvas hidden", "file": "$OUT/broken/blank.html", "broken": "is not blank"},
 {"name": "broken: one solution shown twice", "file": "$OUT/mesh_arm.html", "views": {"a": "#solution=0", "b": "#solution=0&"},
  "differ": ["a", "b"], "broken": "look different"},
 {"name": "broken: red looked for in the collision-free solution", "file": "$OUT/mesh_arm.html",
  "views": {"a": "#solution=0", "b": "#solution=1"}, "red": {"hit": "a", "clear": "b"}, "broken": "drawn red"},
 {"name": "broken: a solution count the page does not report", "file": "$OUT/mesh_arm.html",
  "expect": {"a": {"solutions": 3}}, "broken": "reports solutions=3"}
]}
EOF

status=0
node "$HERE/check.mjs" "$OUT/spec.json" | tee "$OUT/check.log" || status=1
node "$HERE/validate.mjs" "$NPM" "$OUT"/*.glb --broken "$OUT/broken/broken.glb" | tee "$OUT/validate.log" || status=1

p=$(cat "$OUT/check.log" "$OUT/validate.log" | grep -c '^pass: ' || true)
f=$(cat "$OUT/check.log" "$OUT/validate.log" | grep -c '^FAIL: ' || true)
echo "browser suite: $p passed, $f failed"
exit "$status"
