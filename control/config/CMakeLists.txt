# krhr_config: see README 'Code layout'.
