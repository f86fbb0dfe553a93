# Perfect perception: grasp maps drawn from the pile's ground-truth antipodal grasps (the
# labels GG-CNN is trained on), as seen from the camera, occlusion respected. Its success rate
# is the execution ceiling every detector row is read against.
#   python scripts/run.py perception=oracle controller=single_view
_target_: mvp_tasks.perception.oracle.OracleGraspPredictor
crop_size: 300                # the centre square the maps cover (GG-CNN's field of view)
occlusion_tolerance_m: 0.01   # drawn when the depth at a grasp's centre is within this of its top
