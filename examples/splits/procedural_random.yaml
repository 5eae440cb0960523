scenarios:
- scene_id: procedural-tjunction-s300000-i1934
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i2563
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i335
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-tjunction-s300000-i2581
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i2108
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i693
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i993
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-tjunction-s300000-i408
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i1029
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i2343
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i2576
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i2982
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i317
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i623
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-tjunction-s300000-i1156
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-tjunction-s300000-i1566
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-tjunction-s300000-i2102
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-tjunction-s300000-i2125
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-tjunction-s300000-i2431
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-tjunction-s300000-i2712
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-tjunction-s300000-i739
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i424
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i605
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i755
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-tjunction-s300000-i2300
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i1577
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i1586
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i2790
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i2967
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i948
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-tjunction-s300000-i1567
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-tjunction-s300000-i1775
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-tjunction-s300000-i2166
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-tjunction-s300000-i2337
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i1346
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i1095
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i1246
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i1555
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i2069
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i2208
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i1984
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i2204
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i2476
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i2326
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i678
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i1293
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i836
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i1745
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i1115
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i833
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i1183
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i1391
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i2077
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i2238
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i2287
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i2632
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i449
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i522
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i712
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i91
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-straight-s300000-i2478
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1021
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1045
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1186
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1265
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1357
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1725
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1806
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1847
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1974
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i2216
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i2429
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i2960
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i398
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i488
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i622
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i69
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i741
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i974
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-straight-s300000-i1207
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-straight-s300000-i1378
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-intersection-s300000-i334
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i2831
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i2372
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i1991
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i464
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i1922
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i2153
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i2315
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i2517
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i2768
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i6
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i2390
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i2567
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i2355
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i2890
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i2427
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i913
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i1980
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i2421
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i1543
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i2675
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i1893
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i407
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i2664
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i2383
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i291
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i1149
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i1833
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i1409
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i1488
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i1660
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i1828
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i1871
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i2068
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i2273
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i2957
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i751
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i787
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i888
  start_step: 20
  type: changing_lane
- scene_id: procedural-curve-s300000-i1890
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i1288
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i174
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i863
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i77
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i1570
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i657
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i2197
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i1894
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i2651
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i2079
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i2738
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i1792
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i443
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i1517
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i2142
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i2693
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i2219
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i2761
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i327
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i418
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-intersection-s300000-i2159
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i2751
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i2118
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-intersection-s300000-i127
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i1761
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i2456
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i571
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-straight-s300000-i1712
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-intersection-s300000-i1398
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-straight-s300000-i972
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-straight-s300000-i1667
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-straight-s300000-i2830
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-straight-s300000-i1442
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-straight-s300000-i1646
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-straight-s300000-i1899
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-straight-s300000-i195
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-straight-s300000-i419
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-straight-s300000-i52
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-straight-s300000-i998
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-intersection-s300000-i1148
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i1201
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i1318
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i1797
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i187
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i203
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i2318
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i2374
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i2844
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i290
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i757
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i952
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-straight-s300000-i1857
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-straight-s300000-i2196
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-straight-s300000-i2258
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-straight-s300000-i2704
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-straight-s300000-i480
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-straight-s300000-i704
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-straight-s300000-i779
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-straight-s300000-i862
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i1352
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-tjunction-s300000-i1
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1253
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1468
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1709
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1955
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i214
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i2213
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i2218
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i242
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i249
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i2554
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i2641
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i271
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i2802
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i2978
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i307
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i909
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i93
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-tjunction-s300000-i2700
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1193
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1473
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1475
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1696
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1789
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1859
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1866
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i2152
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i2237
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i2302
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i2399
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i2638
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i2690
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i2749
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i2865
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i2941
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i392
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i484
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i628
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i645
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-straight-s300000-i29
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i794
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i606
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i2119
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i652
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i2459
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i2080
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i2168
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i1007
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i2674
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i786
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i2389
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i1177
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i471
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i2979
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i2757
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i547
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i1169
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i1233
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i949
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i548
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i2305
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i2336
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i422
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i1993
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i388
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i2183
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i305
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i2267
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i2164
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i1853
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i2885
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i233
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i2778
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i1154
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i2103
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i1256
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i2189
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i1669
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i890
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
    starting_right_turn: 2
  scored: 302
  mean_score_kept: 0.9197062886992149
  pdm_closed_cls_nr: 91.97062886992148
  log_replay_cls_nr: 96.95998183427322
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
      behind_long_vehicle: 201
      changing_lane: 237
      cut_in: 212
      following_lane_with_lead: 226
      high_lateral_acceleration: 212
      high_magnitude_speed: 211
      low_magnitude_speed: 180
      near_multiple_vehicles: 214
      starting_left_turn: 204
      starting_right_turn: 204
      starting_straight_traffic_light_intersection_traversal: 235
      stationary_in_traffic: 237
      stopping_with_lead: 222
      waiting_for_pedestrian_to_cross: 205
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
      situation_weights: []
      shoulder_width: 1.0
