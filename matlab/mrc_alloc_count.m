function c = mrc_alloc_count()
% MRC_ALLOC_COUNT  Memory and handle counts of the MEX gateway, for leak checks.
%   c = mrc_alloc_count() returns [live_blocks, blocks_ever_allocated, live_handles]: the blocks
%   the library holds through the gateway's counting allocator (every object is created with it)
%   and the number of live handles. Both return to their earlier values when everything created
%   since has been freed.
c = mrcrash_mex('alloc_count');
end
