image_width: 1242
image_height: 375
camera_name: kitti_02
camera_matrix:
  rows: 3
  cols: 3
  data: [721.5377, 0, 609.5593, 0, 721.5377, 172.854, 0, 0, 1]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [0, 0, 0, 0, 0]
