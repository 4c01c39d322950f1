# simcov broker service
