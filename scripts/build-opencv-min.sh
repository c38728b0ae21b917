#!/usr/bin/env bash
# A build of opencv.js with only the functions the engine calls, to measure against the
# pinned package (issue 17; `npm run bench:opencv`). Not part of the app: the app ships
# @techstark/opencv-js. Needs Debian's emscripten (installed here if missing) and OpenCV's
# sources, which come with the opencv-python source distribution on PyPI at the package's
# OpenCV version. Takes tens of minutes on two cores. Writes bench-out/opencv-min/opencv.js;
# with --simd, a build with WebAssembly SIMD (build_js.py's --simd) to bench-out/opencv-min-simd/.
set -euo pipefail
simd=()
out=opencv-min
case "${1:-}" in
  --simd) simd=(--simd); out=opencv-min-simd ;;
  "") ;;
  *) echo "build-opencv-min: unknown argument $1 (known: --simd)" >&2; exit 2 ;;
esac
cd "$(dirname "$0")/.."
OPENCV_VERSION=4.12.0.88 # opencv-python's release of OpenCV 4.12, the version @techstark/opencv-js 4.12.0 packages
work="${DLO_OPENCV_BUILD_DIR:-$HOME/.cache/dlo-shape/opencv-min}"
mkdir -p "$work" "bench-out/$out"

if ! command -v emcc >/dev/null 2>&1; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq emscripten >/dev/null
fi
src="$work/opencv-python-$OPENCV_VERSION"
if [ ! -d "$src/opencv" ]; then
  url=$(curl -fsSL https://pypi.org/simple/opencv-python/ | grep -o "https://[^\"#]*opencv[_-]python-$OPENCV_VERSION.tar.gz" | head -1)
  [ -n "$url" ] || { echo "build-opencv-min: opencv-python $OPENCV_VERSION's source distribution is not on PyPI's index" >&2; exit 1; }
  curl -fsSL "$url" | tar xz -C "$work"
fi
# Debian's emscripten runs its JavaScript tools with the system's node; they need Debian's acorn.
export EMSCRIPTEN=/usr/share/emscripten NODE_PATH=/usr/share/nodejs
modules_off=()
for m in calib3d dnn features2d flann photo objdetect video; do modules_off+=("--cmake_option=-DBUILD_opencv_$m=OFF"); done
config="$PWD/scripts/opencv-min.config.py"
(cd "$src/opencv" && python3 platforms/js/build_js.py "$work/build-$out" --build_wasm "${simd[@]}" --config "$config" "${modules_off[@]}")
cp "$work/build-$out/bin/opencv.js" "bench-out/$out/opencv.js"
echo "build-opencv-min: wrote bench-out/$out/opencv.js; compare it with npm run bench:opencv -- --custom bench-out/$out/opencv.js"
