# In-process backend: one bus per (domain, partition) inside the process (unit tests, tools).
swarmtrack_transport_backend(NAME InProcess SOURCES inprocess.cc registration.cc)
