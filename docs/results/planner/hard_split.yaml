scenarios:
- scene_id: procedural-intersection-s100000-i17
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s100000-i93
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s100000-i53
  start_step: 20
  type: changing_lane
- scene_id: procedural-intersection-s100000-i75
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s100000-i217
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s100000-i54
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s100000-i4
  start_step: 20
  type: changing_lane
- scene_id: procedural-intersection-s100000-i0
  start_step: 20
  type: changing_lane
- scene_id: procedural-tjunction-s100000-i28
  start_step: 20
  type: changing_lane
- scene_id: procedural-intersection-s100000-i204
  start_step: 20
  type: changing_lane
- scene_id: procedural-intersection-s100000-i84
  start_step: 20
  type: changing_lane
- scene_id: procedural-tjunction-s100000-i193
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s100000-i188
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s100000-i55
  start_step: 20
  type: changing_lane
- scene_id: procedural-intersection-s100000-i169
  start_step: 20
  type: changing_lane
- scene_id: procedural-intersection-s100000-i199
  start_step: 20
  type: changing_lane
- scene_id: procedural-intersection-s100000-i239
  start_step: 20
  type: changing_lane
- scene_id: procedural-intersection-s100000-i282
  start_step: 20
  type: changing_lane
- scene_id: procedural-intersection-s100000-i9
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s100000-i230
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s100000-i78
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s100000-i20
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-straight-s100000-i4
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-intersection-s100000-i0
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-straight-s100000-i236
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-straight-s100000-i98
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-straight-s100000-i290
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-straight-s100000-i173
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-intersection-s100000-i58
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-intersection-s100000-i91
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-intersection-s100000-i111
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-intersection-s100000-i205
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-intersection-s100000-i237
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-intersection-s100000-i279
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-intersection-s100000-i31
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-intersection-s100000-i43
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-intersection-s100000-i9
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-intersection-s100000-i92
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-straight-s100000-i249
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-tjunction-s100000-i107
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-tjunction-s100000-i126
  start_step: 20
  type: high_magnitude_speed
meta:
  built_with: PDM-Closed, lowest CLS-NR per type
  per_type_max: 30
  keep: 20
  horizon_s: 15.0
  seed: 0
  scored: 48
  mean_score_kept: 0.9693623254654802
