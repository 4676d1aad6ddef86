# krhr_controller: see README 'Code layout'.
