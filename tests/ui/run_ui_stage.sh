#!/usr/bin/env bash
# The real-UI test stage: build the extension zip (Blender 5.0's CLI from the
# venv), install it in the chroot's Blender 4.3 as a user does, open the UI
# under Xvfb, run viewport_check.py and fail unless every check passed.
set -euo pipefail
cd "$(dirname "$0")/../.."
HERE=tests/ui
bash $HERE/chroot.sh build
rm -rf $HERE/out && mkdir -p $HERE/out dist
ZIP=$(.venv/bin/python -c "from tools import session; print(session.build_zip())")
ZIP=dist/$(basename "$ZIP")
bash $HERE/chroot.sh run "$PWD" "
  export HOME=/tmp/ft-ui-home; rm -rf \$HOME; mkdir -p \$HOME
  blender -b --factory-startup -c extension install-file -r user_default -e /work/$ZIP > $HERE/out/install.log 2>&1
  Xvfb :99 -screen 0 1280x720x24 -nolisten tcp > $HERE/out/xvfb.log 2>&1 &
  XVFB=\$!
  sleep 1
  DISPLAY=:99 timeout 240 blender -noaudio --enable-event-simulate --window-geometry 0 0 1280 720 --python $HERE/viewport_check.py \
     > $HERE/out/blender.log 2>&1 || true
  kill \$XVFB 2>/dev/null || true
  [ -f $HERE/out/flight.blend ] && blender -b $HERE/out/flight.blend -s 2 -e 4 -a > $HERE/out/anim.log 2>&1
  true
"
.venv/bin/python - <<'PY'
import json, sys
path = "tests/ui/out/results.json"
try:
    r = json.load(open(path))
except FileNotFoundError:
    print("ui stage: no results (Blender did not finish); see tests/ui/out/blender.log")
    sys.exit(1)
for k, v in r["checks"].items():
    print("ui %-32s %s  %s" % (k, "ok" if v["ok"] else "FAILED", v["detail"]))
for e in r["errors"]:
    print("ui error:", e)
expected = {"viewport_matches_f12", "rotation_redraws", "view_rotation_changes_image", "setting_change_redraws",
            "cache_still_view_equals_none", "cache_saving_in_stats", "walk_navigation_draws", "key_current_view",
            "sdf_bake_exports_vdb", "f12_render_with_sdf", "compact_rays_equals_one_pass", "pixel_size_while_moving",
            "fractal_fly_speed_follows_de", "viewport_progressive_samples", "gradient_edit_redraws_viewport",
            "formula_browser_has_thumbnails", "tabs_screenshots"}
import glob, os
frames = sorted(os.path.basename(p) for p in glob.glob("tests/ui/out/anim/f_*.png"))
log = glob.glob("tests/ui/out/anim/fractal_tracer_perf_0002-0004.csv")
ok = frames == ["f_0002.png", "f_0003.png", "f_0004.png"] and bool(log)
r["checks"]["blender_b_s_e_a_renders_frames"] = {"ok": ok, "detail": "%s, log %s" % (frames, bool(log))}
print("ui %-32s %s  %s" % ("blender_b_s_e_a_renders_frames", "ok" if ok else "FAILED", r["checks"]["blender_b_s_e_a_renders_frames"]["detail"]))
bad = [k for k, v in r["checks"].items() if not v["ok"]]
missing = expected - set(r["checks"])
if missing:
    print("ui stage: checks not reached:", sorted(missing))
sys.exit(1 if (bad or r["errors"] or missing) else 0)
PY
