# krhr_can: see README 'Code layout'.
