/*
 * fifo_setup.c -- a test plugin whose setup() opens the file named by
 * MMD_TEST_FIFO with a plain open(), as a vendor's model may read a file
 * the user names: on a FIFO with no writer it waits there for one.
 */
#include <fcntl.h>
#include <stdlib.h>
#include <unistd.h>

#define FAULT_NAME fifo_setup
#define BICYCLE_AT_SETUP(s)                                                \
    do {                                                                   \
        const char *fifo_ = getenv("MMD_TEST_FIFO");                       \
        int fd_ = fifo_ ? open(fifo_, O_RDONLY) : -1;                      \
        if (fd_ >= 0)                                                      \
            close(fd_);                                                    \
    } while (0)
#include "fault.h"
