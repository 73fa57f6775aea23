alight_test(link_test SOURCES link_loopback_test.cpp LIBS alight::link)
