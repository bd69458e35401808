# Whole-body grasping: J_grasp = J_enc(T); success = enclosure + retention.
name: grasp
direction_deg: null   # release direction, measured in the x-z plane from +x (throw only)
v_min_mps: 0.0        # minimum release speed (throw only)
