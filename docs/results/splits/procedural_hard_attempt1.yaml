scenarios:
- scene_id: procedural-intersection-s300000-i2064
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i2299
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i2373
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i335
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i46
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i85
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i2391
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i2855
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-tjunction-s300000-i89
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i1801
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i1838
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i2652
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-tjunction-s300000-i1531
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-tjunction-s300000-i2708
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i9
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-tjunction-s300000-i1388
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-tjunction-s300000-i2866
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i111
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i1116
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i1343
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i2146
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-tjunction-s300000-i371
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i476
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i154
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i2470
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i152
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i353
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-tjunction-s300000-i2518
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i1346
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i2096
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-tjunction-s300000-i1524
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i1024
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i155
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i1597
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i1043
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-tjunction-s300000-i1672
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-tjunction-s300000-i1854
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-tjunction-s300000-i2755
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-tjunction-s300000-i2949
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i145
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i1142
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i119
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i2081
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i425
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i438
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i954
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i1191
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i127
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i381
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i146
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i2723
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i1293
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i1992
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i2958
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i2969
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i678
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i698
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i2559
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i1537
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i32
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i1003
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1514
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1009
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1021
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1171
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1316
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1354
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1362
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1390
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i144
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1479
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i148
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1506
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i151
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1539
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1653
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1708
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1714
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1819
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1831
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-straight-s300000-i1218
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-tjunction-s300000-i977
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i2305
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i653
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i2409
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i1509
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i2647
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i207
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i2693
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i10
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i2372
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i2597
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i1099
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i1278
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i452
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i2002
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i1968
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i2364
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i2629
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i131
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i1104
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i1543
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i749
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i2169
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i2095
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i1144
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i1547
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i1418
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i2936
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i43
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i1161
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i939
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i2793
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i2642
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i1720
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i844
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i2293
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i195
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i1893
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i2596
  start_step: 20
  type: changing_lane
- scene_id: procedural-curve-s300000-i2338
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i2403
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i475
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i531
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i2904
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i1931
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i2035
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i2808
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i1646
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i2715
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i291
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i77
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i735
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i312
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i2730
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i1572
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i893
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i2118
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i2959
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i419
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i475
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i531
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-intersection-s300000-i662
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-intersection-s300000-i954
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i2035
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i756
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i1215
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i1646
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i1565
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i856
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i1776
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-intersection-s300000-i1070
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i1530
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i1525
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i2817
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i1920
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i1064
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-straight-s300000-i895
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i2401
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i2883
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-straight-s300000-i1286
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-straight-s300000-i2291
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i102
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i1316
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i1362
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i1374
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i1539
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i1582
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i16
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i1846
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i1965
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i2483
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i2489
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i2822
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i2860
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i2873
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i306
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i398
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i445
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i482
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i885
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-tjunction-s300000-i2507
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i766
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i104
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1443
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i2295
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i265
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-tjunction-s300000-i1
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1037
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1094
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1198
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1295
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i134
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1444
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1486
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1594
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1704
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1705
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1709
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1758
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1015
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1132
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1158
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1269
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1341
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1352
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1361
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1372
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1482
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1493
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1557
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i166
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1696
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1735
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1744
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1779
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1782
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1787
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1796
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1836
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-straight-s300000-i229
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i170
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i1250
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i1540
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i705
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i2870
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i2119
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i621
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i652
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i761
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i2681
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i655
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i656
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i1552
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i1050
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i1041
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i262
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i255
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i466
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i919
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i761
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i2219
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i2880
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i2336
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i1733
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i1335
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i1344
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i797
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i369
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i1840
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i1993
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i1011
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i1786
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i2869
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i2498
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i1186
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i1982
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i2890
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i1145
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i2546
  start_step: 20
  type: behind_long_vehicle
meta:
  built_with: PDM-Closed, lowest CLS-NR per type
  pick: lowest
  per_type_max: 60
  keep: 20
  horizon_s: 15.0
  seed: 0
  scored: 748
  mean_score_kept: 0.7988448621108042
  pdm_closed_cls_nr: 80.79856245371823
  log_replay_cls_nr: 86.02486954527329
  scenarios: 251
  types:
    behind_long_vehicle: 20
    changing_lane: 20
    following_lane_with_lead: 20
    high_lateral_acceleration: 20
    high_magnitude_speed: 20
    low_magnitude_speed: 20
    near_multiple_vehicles: 20
    starting_left_turn: 20
    starting_right_turn: 20
    starting_straight_traffic_light_intersection_traversal: 20
    stationary_in_traffic: 20
    stopping_with_lead: 20
    waiting_for_pedestrian_to_cross: 20
  scenes:
    count: 3000
    duration_s:
    - 17.5
    procedural_seeds:
      300000: 3000
    situations:
      behind_long_vehicle: 214
      changing_lane: 220
      following_lane_with_lead: 233
      high_lateral_acceleration: 251
      high_magnitude_speed: 234
      low_magnitude_speed: 220
      near_multiple_vehicles: 224
      starting_left_turn: 221
      starting_right_turn: 222
      starting_straight_traffic_light_intersection_traversal: 255
      stationary_in_traffic: 240
      stopping_with_lead: 254
      waiting_for_pedestrian_to_cross: 212
