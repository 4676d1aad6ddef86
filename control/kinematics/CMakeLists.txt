# krhr_kinematics: see README 'Code layout'.
