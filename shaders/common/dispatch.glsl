// Linear indices of a one-dimensional job dispatched as a 2D grid of workgroups
// (vk_core::dispatch_grid): maxComputeWorkGroupCount[0] is only 65,535 on many devices, so a
// job of more than 65,535 groups (6 million smooth samples of a 200,000-strand groom in groups
// of 64) spreads its groups over y as well. The index runs along x first, so a job under the
// limit (y = 1) sees exactly the indices of a plain 1D dispatch.
//
// Macros, not functions: gl_WorkGroupSize is only defined after the shader's local_size
// layout, and a function included above that layout silently reads (1, 1, 1) from glslang.
#ifndef NALU_DISPATCH_GLSL
#define NALU_DISPATCH_GLSL

// This invocation's index in the whole job.
#define linear_invocation_index() \
    (gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * (gl_NumWorkGroups.x * gl_WorkGroupSize.x))

// This workgroup's index in the whole job.
#define linear_workgroup_index() (gl_WorkGroupID.x + gl_WorkGroupID.y * gl_NumWorkGroups.x)

#endif
