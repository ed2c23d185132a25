#!/usr/bin/env bash
# Set up a fresh Debian machine with Python 3.11: Mesa EGL (the GPU context
# bpy gets headless), Node.js (the Flamenco job type's tests), a venv with
# bpy and the test tools (openjd-cli among them).
#   bash tools/setup.sh                    # .venv with bpy 5.0.1 (requirements.txt)
#   bash tools/setup.sh 4.5.17 .venv-4.5   # another Blender as a module, in its own venv
set -euo pipefail
cd "$(dirname "$0")/.."
BPY=${1:-}
VENV=${2:-.venv}

need=()
# nodejs: the tests compile the Flamenco job type (farm/flamenco) under Node.
for pkg in libegl1 libegl-mesa0 libgl1-mesa-dri nodejs; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || need+=("$pkg")
done
if [ ${#need[@]} -gt 0 ]; then
  echo "setup: installing ${need[*]}"
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${need[@]}"
fi

PY=${PYTHON:-python3.11}
if ! command -v "$PY" >/dev/null; then
  echo "setup: $PY not found: Fractal Tracer's tests need Python 3.11 (bpy is built for it)" >&2
  exit 1
fi
[ -x "$VENV/bin/python" ] || "$PY" -m venv "$VENV"
if [ -n "$BPY" ]; then
  # The same tools, another bpy.
  grep -v '^bpy==' requirements.txt > "$VENV/requirements.txt"
  echo "bpy==$BPY" >> "$VENV/requirements.txt"
  "$VENV/bin/python" -m pip install -q --disable-pip-version-check -r "$VENV/requirements.txt"
else
  "$VENV/bin/python" -m pip install -q --disable-pip-version-check -r requirements.txt
fi
echo "setup: ready ($VENV, Python $("$VENV/bin/python" -c 'import sys; print(sys.version.split()[0])'), bpy $("$VENV/bin/python" -c 'import importlib.metadata as m; print(m.version("bpy"))'))"
