# simcov constellation service
