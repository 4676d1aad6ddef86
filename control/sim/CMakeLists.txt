# krhr_sim: see README 'Code layout'.
