# krhr_store: see README 'Code layout'.
