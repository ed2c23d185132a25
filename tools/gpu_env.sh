# Sourced on the lent NVIDIA machine (see ../shared/notes/gpu-machine.md):
# unpack the Python 3.11 + bpy bundle gathered in /root/bundle and /root/debs
# once, and set PY and the environment Blender needs there.
# The .debs are Debian 12's; they go to a root of their own, not over the
# machine's /, so none of its newer libraries (libbsd, libmd, libxcb) is
# replaced under the processes already running there.
SYS=/root/sys
if [ ! -x /root/py/py311/bin/python3.11 ]; then
  mkdir -p $SYS /root/py
  for f in /root/debs/*.deb; do dpkg -x "$f" $SYS; done
  ZSTD=$(command -v zstd || echo $SYS/usr/bin/zstd)
  cat /root/bundle/part* | $ZSTD -d -q | tar xf - -C /root/py
fi
export LD_LIBRARY_PATH=/root/py/py311/lib:$SYS/usr/lib/x86_64-linux-gnu:$SYS/lib/x86_64-linux-gnu \
  PYTHONHOME=/root/py/py311 \
  __EGL_VENDOR_LIBRARY_FILENAMES=/usr/local/nvidia/share/glvnd/egl_vendor.d/10_nvidia.json
PY=/root/py/py311/bin/python3.11
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader > "$OUT/gpu.txt" 2>&1
