swarm_add_test(test_shm_cleanup SOURCES test_shm_cleanup.cpp LIBS swarm_wire)
