# krhr_canopen: see README 'Code layout'.
