# Stage plugins shipped with cohandle, one folder per stage kind.
add_subdirectory(segmenters)
