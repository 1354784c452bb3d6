# eyeloop::vision: target poses from images (AprilTag 36h11 with ViSP's detector, chessboard
# with OpenCV), for `eyeloop poses`.
