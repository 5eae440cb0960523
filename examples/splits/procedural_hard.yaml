scenarios:
- scene_id: procedural-tjunction-s300000-i1934
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i924
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i2563
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i1801
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-tjunction-s300000-i1459
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-tjunction-s300000-i775
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-tjunction-s300000-i2581
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i2108
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-tjunction-s300000-i725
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
- scene_id: procedural-intersection-s300000-i2272
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i555
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i693
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i720
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i993
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-tjunction-s300000-i1436
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-tjunction-s300000-i1687
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-tjunction-s300000-i257
  start_step: 20
  type: starting_left_turn
- scene_id: procedural-intersection-s300000-i1729
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i1856
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i2071
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i2078
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i2146
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-tjunction-s300000-i2166
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-tjunction-s300000-i2507
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-tjunction-s300000-i739
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-tjunction-s300000-i26
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i424
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i441
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-tjunction-s300000-i2180
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-tjunction-s300000-i371
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i605
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i755
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-tjunction-s300000-i977
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-tjunction-s300000-i2300
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-tjunction-s300000-i975
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-tjunction-s300000-i1953
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-tjunction-s300000-i962
  start_step: 20
  type: starting_right_turn
- scene_id: procedural-intersection-s300000-i1155
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i1957
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i2100
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i2614
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i2968
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i315
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i425
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i438
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i669
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i961
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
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
- scene_id: procedural-intersection-s300000-i1664
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i2976
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i678
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i1538
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i1142
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-intersection-s300000-i1293
  start_step: 20
  type: starting_straight_traffic_light_intersection_traversal
- scene_id: procedural-straight-s300000-i2478
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-straight-s300000-i1338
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
- scene_id: procedural-intersection-s300000-i1201
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1265
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1273
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1305
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1311
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1357
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1407
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i143
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i151
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1529
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1541
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1579
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i16
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1694
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-intersection-s300000-i1723
  start_step: 20
  type: stopping_with_lead
- scene_id: procedural-straight-s300000-i2460
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i1378
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i1415
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i1003
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i2619
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i1287
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-intersection-s300000-i334
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i2831
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i1728
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i272
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i10
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i2372
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i829
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i2168
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i641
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
- scene_id: procedural-straight-s300000-i1968
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i1791
  start_step: 20
  type: following_lane_with_lead
- scene_id: procedural-straight-s300000-i1543
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i917
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i385
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i2675
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i2511
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i1564
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i2448
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i1893
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i133
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i1776
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i2952
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i916
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i1424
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
- scene_id: procedural-straight-s300000-i252
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i1101
  start_step: 20
  type: changing_lane
- scene_id: procedural-straight-s300000-i2715
  start_step: 20
  type: changing_lane
- scene_id: procedural-curve-s300000-i1628
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i2323
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i2600
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i403
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i418
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i551
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i571
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i1890
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i778
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i2288
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i1288
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i287
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i174
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i863
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i1812
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i77
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i1747
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i2501
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i1540
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i370
  start_step: 20
  type: high_lateral_acceleration
- scene_id: procedural-curve-s300000-i2859
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-intersection-s300000-i2159
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-intersection-s300000-i691
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i2751
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i2118
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i1886
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i2324
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i190
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-intersection-s300000-i127
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i2440
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i1761
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i2839
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i2456
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-straight-s300000-i684
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-curve-s300000-i131
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-straight-s300000-i1439
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-straight-s300000-i1712
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-straight-s300000-i2756
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-intersection-s300000-i1398
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-straight-s300000-i1182
  start_step: 20
  type: high_magnitude_speed
- scene_id: procedural-straight-s300000-i1919
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i1148
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i1318
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i1679
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i1797
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i1806
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i187
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i1911
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i1916
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i203
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i2034
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i2052
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i2244
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i2318
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i2374
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i246
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i2533
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i2755
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i2844
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i290
  start_step: 20
  type: low_magnitude_speed
- scene_id: procedural-intersection-s300000-i1644
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1352
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i104
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i2470
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-tjunction-s300000-i1
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-tjunction-s300000-i2303
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1072
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1253
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1269
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1294
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1460
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1468
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1493
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1598
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1709
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1832
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1887
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1945
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1955
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i2051
  start_step: 20
  type: waiting_for_pedestrian_to_cross
- scene_id: procedural-intersection-s300000-i1015
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1107
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1131
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1193
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i129
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i135
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i138
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1473
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1475
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1478
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1528
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1557
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1573
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1696
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-intersection-s300000-i1735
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
- scene_id: procedural-intersection-s300000-i1866
  start_step: 20
  type: stationary_in_traffic
- scene_id: procedural-straight-s300000-i67
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i167
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i1283
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i638
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i29
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i794
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i170
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i606
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i2259
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i2870
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i590
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i945
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i2119
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i1026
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
- scene_id: procedural-straight-s300000-i230
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i2182
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i2884
  start_step: 20
  type: near_multiple_vehicles
- scene_id: procedural-straight-s300000-i548
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i2206
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i1902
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
- scene_id: procedural-straight-s300000-i2908
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i1993
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i855
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i2162
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i2067
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i1202
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i388
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i1286
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i2183
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i894
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i1451
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i611
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i1655
  start_step: 20
  type: behind_long_vehicle
- scene_id: procedural-straight-s300000-i913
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
    starting_right_turn: 2
    waiting_for_pedestrian_to_cross: 4
  scored: 743
  mean_score_kept: 0.7868302911002681
  pdm_closed_cls_nr: 78.68302911002681
  log_replay_cls_nr: 95.86710085855574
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
