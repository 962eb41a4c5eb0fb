# v7 with wedge-like fingertips (thesis §7.6, Table 7.4).
schema_version: 1
extends: v7
description: DASH v7 with wedge fingertips

finger:
  fingertip:
    shape: wedge               # Table 7.4 "v7-wedge"
    edge_mm: 1.73              # ASSUMPTION: the thesis gives no v7-wedge sizes; v3's wedge (Table 5.3)
    thickness_mm: 7.98         # ASSUMPTION: as above
