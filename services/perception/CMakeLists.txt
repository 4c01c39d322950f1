# simcov perception service
