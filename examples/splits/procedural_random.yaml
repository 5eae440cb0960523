scenarios:
- scene_id: procedural-intersection-s300000-i46
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i2685
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i1165
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i1838
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-tjunction-s300000-i775
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-tjunction-s300000-i2419
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-tjunction-s300000-i257
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-tjunction-s300000-i360
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i2413
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-tjunction-s300000-i2644
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-tjunction-s300000-i434
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i1029
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i1381
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i24
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i2982
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i540
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-tjunction-s300000-i1339
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-tjunction-s300000-i1691
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-tjunction-s300000-i686
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-tjunction-s300000-i956
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i169
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i1810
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
- scene_id: procedural-intersection-s300000-i2741
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i424
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i707
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i1024
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i1030
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i1586
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i2544
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i2820
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-tjunction-s300000-i1567
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-tjunction-s300000-i2223
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-tjunction-s300000-i2769
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-tjunction-s300000-i70
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i1260
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i152
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i2530
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i1604
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i2968
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i315
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i2562
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i2295
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i2989
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i698
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i836
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i283
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i162
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i304
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i858
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i115
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i1428
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i1492
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i1603
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i1914
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i2106
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i2583
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i2613
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-straight-s300000-i1963
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-straight-s300000-i1071
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1021
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1040
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1298
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i144
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1607
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1986
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1998
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i2151
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i2354
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i2363
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i2724
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i280
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i2947
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i426
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i482
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i499
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i882
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i974
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-straight-s300000-i167
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i2114
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i1338
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i651
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i2786
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i2350
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i842
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i875
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i1076
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i1686
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i879
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i915
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i1451
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i2672
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i2795
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i1658
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i2930
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-intersection-s300000-i1589
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-intersection-s300000-i2191
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i1080
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i996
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
- scene_id: procedural-straight-s300000-i254
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i587
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i2307
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i333
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i1266
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i744
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i402
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i1435
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i1985
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i1101
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i262
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i179
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i863
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i1017
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i287
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i343
  start_step: 20
  type: changing_lane
- scene_id: procedural-curve-s300000-i1830
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i1662
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i2512
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i2182
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i2501
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i255
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i764
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i919
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i2564
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i490
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i1761
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i213
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i2780
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i2202
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i2504
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i1673
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i1722
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i2622
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i22
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i1449
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i2737
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i1868
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i665
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i949
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-straight-s300000-i2169
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i1792
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-straight-s300000-i433
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i2110
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i1120
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-straight-s300000-i721
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-straight-s300000-i273
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-straight-s300000-i2901
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-straight-s300000-i2796
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-straight-s300000-i192
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i1233
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-intersection-s300000-i206
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-straight-s300000-i1525
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-straight-s300000-i2262
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-straight-s300000-i2292
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-straight-s300000-i884
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-intersection-s300000-i1732
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i1834
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i2005
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i2190
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i79
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i827
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-straight-s300000-i1090
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-straight-s300000-i1261
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-straight-s300000-i134
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-straight-s300000-i1444
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-straight-s300000-i2222
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-straight-s300000-i242
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-straight-s300000-i2667
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-straight-s300000-i2695
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-straight-s300000-i2848
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-straight-s300000-i2916
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-straight-s300000-i301
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-straight-s300000-i386
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-straight-s300000-i395
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-tjunction-s300000-i646
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i103
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1992
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1232
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1468
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1587
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1598
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1782
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1909
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1930
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i2051
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i2150
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i238
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i2554
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i2978
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i2983
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i409
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i441
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i714
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i87
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-tjunction-s300000-i2486
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i0
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1060
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1131
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1136
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1158
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i135
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1528
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1789
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i2346
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i2690
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i2800
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i2860
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i2941
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i306
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i455
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i628
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i63
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i730
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i861
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i927
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-straight-s300000-i67
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i1283
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i1287
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i1693
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i1026
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i2080
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i1560
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i240
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i303
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i2657
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i2389
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i1500
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i2979
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i1044
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i1771
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i1741
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i706
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i903
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i1113
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i1172
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i2880
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i2336
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i369
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i2567
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i1982
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i2377
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i66
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i2047
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i1414
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i1847
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i965
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i2127
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i1939
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i738
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i1702
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i1127
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i347
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i930
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i1320
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i1908
  start_step: 20
  type: behind_long_vehicle
meta:
  built_with: PDM-Closed, random per type
  pick: random
  per_type_max: 24
  keep: 20
  horizon_s: 15.0
  seed: 0
  min_log_replay: 0.5
  rejected_by_log_replay:
    starting_right_turn: 1
  scored: 307
  mean_score_kept: 0.8848394881150956
  pdm_closed_cls_nr: 88.48394881150956
  log_replay_cls_nr: 97.03833887797268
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
