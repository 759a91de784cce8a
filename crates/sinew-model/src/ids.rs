//! Typed indices into the [`crate::Model`] tables.

macro_rules! id_type {
    ($(#[$m:meta])* $name:ident) => {
        $(#[$m])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub struct $name(pub u32);
        impl $name {
            /// The index as `usize`, for table access.
            #[inline]
            pub fn idx(self) -> usize {
                self.0 as usize
            }
        }
    };
}

id_type!(
    /// Index into `Model::bodies`; `BodyId(0)` is always ground.
    BodyId
);
id_type!(
    /// Index into `Model::joints` (tree order: a joint's parent body is ground or the child of an earlier joint).
    JointId
);
id_type!(
    /// Index into `Model::coordinates`; equal to the index of the coordinate's mobility in `q`, `u`, `tau`.
    CoordId
);
id_type!(
    /// Index into `Model::forces`.
    ForceId
);
id_type!(
    /// Index into `Model::wrap_objects`.
    WrapId
);
