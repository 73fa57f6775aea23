# The landing target: the paper's nested eArUco. Target frame: origin at
# the centre, x to the right and y up on the printed page, z out of the page.
dictionary: DICT_4X4_1000     # id 979 exists only in this dictionary
quiet_zone_cells: 1           # white margin around the outer marker, in its cells (>= 1)
markers:
  - id: 190                   # outer; its centre cells are white, which leaves room for the inner
    side_m: 0.285
    center_m: [0.0, 0.0]
    rotation_deg: 0
  - id: 979                   # inner, centred in the outer
    side_m: 0.05
    center_m: [0.0, 0.0]
    rotation_deg: 0
