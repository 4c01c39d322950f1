# simcov dashboard service
