# simcov common service
