"""Registration: a reference image brought into the query's frame (``registration=homography | fast``)
and the GT pairs' homographies the temporal pass warps by (docs/architecture.md §6.11, §7.1)."""
