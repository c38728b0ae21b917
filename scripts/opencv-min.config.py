# The functions of opencv.js the engine calls (web/src/engine/cvops.ts), for
# scripts/build-opencv-min.sh: OpenCV's build_js.py exports only these (and its Mat helpers).
core = {'': ['bitwise_not']}
imgproc = {'': ['resize', 'warpAffine', 'Canny', 'distanceTransform', 'getStructuringElement', 'erode']}
white_list = makeWhiteList([core, imgproc])
