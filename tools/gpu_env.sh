# Sourced on the lent NVIDIA machine (see ../shared/notes/gpu-machine.md):
# unpack the Python 3.11 + bpy bundle gathered in /root/bundle and /root/debs
# once, and set PY and the environment Blender needs there.
if [ ! -x /root/py/py311/bin/python3.11 ]; then
  for f in /root/debs/*.deb; do dpkg -x "$f" /; done; ldconfig
  mkdir -p /root/py && cat /root/bundle/part* | zstd -d -q | tar xf - -C /root/py
fi
export LD_LIBRARY_PATH=/root/py/py311/lib PYTHONHOME=/root/py/py311 \
  __EGL_VENDOR_LIBRARY_FILENAMES=/usr/local/nvidia/share/glvnd/egl_vendor.d/10_nvidia.json
PY=/root/py/py311/bin/python3.11
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader > "$OUT/gpu.txt" 2>&1
