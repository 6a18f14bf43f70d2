"""`make paper`: the paper's Sec. III results (figures, NRMSE sweep, Tables I/II) into build/paper/."""
