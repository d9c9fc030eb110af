print('single)
