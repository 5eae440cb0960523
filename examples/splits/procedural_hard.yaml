scenarios:
- scene_id: procedural-intersection-s300000-i1124
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i13
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i2092
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i2626
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i34
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i46
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i2685
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-tjunction-s300000-i1100
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-tjunction-s300000-i1263
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-tjunction-s300000-i1466
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-tjunction-s300000-i26
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i1165
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i1838
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-tjunction-s300000-i2053
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-tjunction-s300000-i775
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i62
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i2299
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i2779
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i674
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i693
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i1175
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i169
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i1810
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i2071
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i2078
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i781
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-tjunction-s300000-i1730
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-tjunction-s300000-i2256
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-tjunction-s300000-i2402
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-tjunction-s300000-i2507
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-tjunction-s300000-i454
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i2888
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i2741
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i424
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i50
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i707
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i774
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i798
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i2241
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-tjunction-s300000-i977
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i108
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i1142
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i1155
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i119
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i1604
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i1972
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i2081
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i2407
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i2807
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i2968
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i302
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i315
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i439
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i669
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i2562
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i608
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i2107
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i2295
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i2976
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i2989
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-straight-s300000-i1963
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-straight-s300000-i1338
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-straight-s300000-i1071
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1514
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1021
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1040
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1151
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1160
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1265
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1298
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1318
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1407
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i144
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1516
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1573
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i16
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1607
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1613
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1732
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1834
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1194
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i167
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i2464
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i2114
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i2206
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i2305
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i1902
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i506
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i2733
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i2540
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i651
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i10
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i1490
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i2010
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i647
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i641
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i2786
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i2065
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i1592
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i1791
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i1084
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i1971
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i996
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i1247
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i494
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i2991
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i1876
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i809
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i957
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i254
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i636
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i2188
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i2405
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i587
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i559
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i1270
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i2307
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i359
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i333
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i1266
  start_step: 20
  type: changing_lane
- scene_id: procedural-curve-s300000-i1830
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i2274
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i2600
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i2760
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i971
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i1785
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i1548
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i1912
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i1288
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i2751
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i2422
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i1803
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i1662
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i1552
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i2512
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i1812
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i2182
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i2645
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i1747
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i2501
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i2688
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-straight-s300000-i1921
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-straight-s300000-i535
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i2737
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i1868
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i2522
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i665
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i561
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i949
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i1290
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i2079
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-straight-s300000-i2169
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i1792
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-straight-s300000-i2013
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-straight-s300000-i433
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-straight-s300000-i2697
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i188
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i352
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i2879
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i2110
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-intersection-s300000-i477
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i11
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i1362
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i1804
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i1846
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i187
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i2005
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i2034
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i2190
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i2216
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i2234
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i2348
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i2601
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i2603
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i436
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i445
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i470
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i604
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i69
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i712
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i2355
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i711
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i103
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1292
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1992
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-tjunction-s300000-i1567
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1034
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1232
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1276
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1403
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1468
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1492
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1504
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1574
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1587
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1598
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i164
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1656
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1782
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1787
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i0
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1060
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1107
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1131
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1132
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1136
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1158
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1277
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i129
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i135
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1473
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1528
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i158
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1627
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i166
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1779
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1789
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1836
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1859
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1892
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-straight-s300000-i67
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i1283
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i638
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i2268
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i1287
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i1114
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i1693
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i88
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i2259
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i1762
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i590
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i1728
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i1026
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i780
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i2080
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i1018
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i329
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i2852
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i752
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i1560
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i2880
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i2316
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i2336
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i1335
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i1344
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i369
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i1993
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i2054
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i2067
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i2567
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i2637
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i1982
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i215
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i1268
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i677
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i2818
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i2377
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i575
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i66
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i822
  start_step: 20
  type: behind_long_vehicle
meta:
  built_with: PDM-Closed, lowest CLS-NR per type
  pick: lowest
  per_type_max: 60
  keep: 20
  horizon_s: 15.0
  seed: 0
  min_log_replay: 0.5
  rejected_by_log_replay:
    low_magnitude_speed: 1
    starting_right_turn: 2
    starting_straight_traffic_light_intersection_traversal: 2
    waiting_for_pedestrian_to_cross: 1
  scored: 747
  mean_score_kept: 0.7097820125764459
  pdm_closed_cls_nr: 70.97820125764459
  log_replay_cls_nr: 95.35101065366058
  scenarios: 260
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
      behind_long_vehicle: 180
      blocked_lane: 181
      changing_lane: 203
      cut_in: 202
      following_lane_with_lead: 186
      high_lateral_acceleration: 182
      high_magnitude_speed: 179
      low_magnitude_speed: 173
      near_multiple_vehicles: 178
      starting_left_turn: 176
      starting_right_turn: 185
      starting_straight_traffic_light_intersection_traversal: 211
      stationary_in_traffic: 213
      stopping_with_lead: 196
      unprotected_left_turn: 182
      waiting_for_pedestrian_to_cross: 173
    shoulder_width_m:
      1.0: 3000
  generator:
    generator: surround_aug.io.procedural
    seed: 300000
    n: 3000
    config:
      kinds:
      - intersection
      - tjunction
      - straight
      kind_weights:
      - 0.5
      - 0.3
      - 0.2
      duration_s: 17.5
      dt: 0.1
      sim_dt: 0.4
      vehicle_gap_m: 35.0
      arrival_rate: 0.08
      turn_weights:
      - 0.4
      - 0.3
      - 0.3
      lane_change_prob: 0.3
      truck_prob: 0.07
      bicycle_prob: 0.1
      pedestrian_rate: 1.5
      parked_prob: 0.3
      green_s: 6.0
      yellow_s: 3.0
      all_red_s: 1.0
      walk_s: 6.0
      clearance_s: 3.0
      noise:
        position_std: 0.0
        heading_std: 0.0
        dropout_rate: 0.0
        dropout_steps:
        - 1
        - 5
      situations:
      - starting_left_turn
      - starting_right_turn
      - unprotected_left_turn
      - starting_straight_traffic_light_intersection_traversal
      - following_lane_with_lead
      - behind_long_vehicle
      - stopping_with_lead
      - stationary_in_traffic
      - waiting_for_pedestrian_to_cross
      - low_magnitude_speed
      - near_multiple_vehicles
      - high_lateral_acceleration
      - changing_lane
      - cut_in
      - high_magnitude_speed
      - blocked_lane
      situation_weights: []
      shoulder_width: 1.0
      driver_types: []
      driver_type_weights: []
      permissive_left: 0.0
