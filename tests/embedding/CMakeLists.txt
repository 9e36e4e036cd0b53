# The C API test and the installed-package consumer test (issue #6).
