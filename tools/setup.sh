#!/usr/bin/env bash
# Set up a fresh Debian machine with Python 3.11: Mesa EGL (the GPU context
# bpy gets headless), Node.js (the Flamenco job type's tests), a venv with
# bpy and the test tools (openjd-cli among them).
#   bash tools/setup.sh                    # .venv with bpy 5.0.1 (requirements.txt)
#   bash tools/setup.sh 4.5.17 .venv-4.5   # another Blender as a module, in its own venv
#   bash tools/setup.sh 5.2.3 .venv-5.2    # Blender 5.2 LTS: Python 3.13 and numpy 2 (its wheel's own)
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

# Each Blender as a module is built for one Python: 3.11 up to 5.0, 3.13
# from 5.1 (its wheel also needs numpy 2).
case "$BPY" in
  5.[1-9]*|[6-9].*) PYV=3.13; NUMPY=numpy==2.2.6 ;;
  *) PYV=3.11; NUMPY= ;;
esac
PY=${PYTHON:-}
if [ -z "$PY" ]; then
  for cand in "python$PYV" "$HOME/.pyenv/versions/$PYV"*/bin/"python$PYV" "/usr/local/bin/python$PYV"; do
    if command -v "$cand" >/dev/null 2>&1 && "$cand" -c 'import venv' >/dev/null 2>&1; then PY=$cand; break; fi
  done
fi
if [ -z "$PY" ]; then
  echo "setup: no working python$PYV found: bpy ${BPY:-5.0.1} is built for Python $PYV (set PYTHON=/path/to/python$PYV)" >&2
  exit 1
fi
[ -x "$VENV/bin/python" ] || "$PY" -m venv "$VENV"
if [ -n "$BPY" ]; then
  # The same tools, another bpy (and numpy where that bpy needs another).
  if [ -n "$NUMPY" ]; then
    grep -v -E '^(bpy|numpy)==' requirements.txt > "$VENV/requirements.txt"
    echo "$NUMPY" >> "$VENV/requirements.txt"
  else
    grep -v '^bpy==' requirements.txt > "$VENV/requirements.txt"
  fi
  echo "bpy==$BPY" >> "$VENV/requirements.txt"
  "$VENV/bin/python" -m pip install -q --disable-pip-version-check -r "$VENV/requirements.txt"
else
  "$VENV/bin/python" -m pip install -q --disable-pip-version-check -r requirements.txt
fi
echo "setup: ready ($VENV, Python $("$VENV/bin/python" -c 'import sys; print(sys.version.split()[0])'), bpy $("$VENV/bin/python" -c 'import importlib.metadata as m; print(m.version("bpy"))'))"
