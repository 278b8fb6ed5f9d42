#!/usr/bin/env bash
# Debian packages the tests need: a virtual display, xdotool, xwd (x11-apps), ImageMagick and
# tesseract-ocr (viewer teleop tests: key presses, screenshots, OCR of the overlay),
# OSMesa (offscreen rendering without a GPU), ffmpeg, ROS 1 (roscore, rospy, messages), and tmux
# (the live terminal display of `sapomdp teleop --input terminal`, driven in a pseudo-terminal),
# the HID API library pyspacemouse opens a SpaceMouse with (`--input spacemouse`), and chromium
# (the run explorer's web viewer screenshotted headless, with SwiftShader's software WebGL).
# Installs them with apt-get when running as root; otherwise says what is missing.
set -euo pipefail
packages=(xvfb xdotool tmux libhidapi-hidraw0 x11-apps imagemagick tesseract-ocr libosmesa6 ros-core python3-rospy python3-geometry-msgs python3-std-msgs
          python3-visualization-msgs python3-sensor-msgs python3-rosbag chromium)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
if [ "$(id -u)" -eq 0 ]; then
  echo "installing Debian packages: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
else
  echo "not root: cannot install ${missing[*]}; tests that need them will fail" >&2
fi
