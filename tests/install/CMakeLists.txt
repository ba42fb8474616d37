# owned by a helper; filled in below
