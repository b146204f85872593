//! Small rigid-body algebra: 3-vectors, rotation matrices and poses.
//!
//! Only what the leg kinematics needs; a 3x3 matrix is a `[[f64; 3]; 3]` in row-major
//! order, so `m[r][c]` is row `r`, column `c`.

/// A 3-vector, metres unless said otherwise.
pub type Vec3 = [f64; 3];
/// A rotation matrix, row-major.
pub type Mat3 = [[f64; 3]; 3];

/// Identity rotation.
pub const IDENTITY: Mat3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// Rotation about x by `a` radians (right-hand rule).
pub fn rot_x(a: f64) -> Mat3 {
    let (s, c) = a.sin_cos();
    [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]
}

/// Rotation about y by `a` radians (right-hand rule).
pub fn rot_y(a: f64) -> Mat3 {
    let (s, c) = a.sin_cos();
    [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]
}

/// Rotation about z by `a` radians (right-hand rule).
///
/// ```
/// let r = gait_walk::frame::rot_z(std::f64::consts::FRAC_PI_2);
/// let v = gait_walk::frame::mat_vec(&r, &[1.0, 0.0, 0.0]);
/// assert!((v[0] - 0.0).abs() < 1e-15 && (v[1] - 1.0).abs() < 1e-15);
/// ```
pub fn rot_z(a: f64) -> Mat3 {
    let (s, c) = a.sin_cos();
    [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
}

/// Matrix product `a * b`.
pub fn mat_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut m = [[0.0; 3]; 3];
    for (r, row) in m.iter_mut().enumerate() {
        for (c, v) in row.iter_mut().enumerate() {
            *v = (0..3).map(|k| a[r][k] * b[k][c]).sum();
        }
    }
    m
}

/// Transpose (the inverse of a rotation).
pub fn transpose(a: &Mat3) -> Mat3 {
    let mut m = [[0.0; 3]; 3];
    for (r, row) in m.iter_mut().enumerate() {
        for (c, v) in row.iter_mut().enumerate() {
            *v = a[c][r];
        }
    }
    m
}

/// Matrix times vector.
pub fn mat_vec(a: &Mat3, v: &Vec3) -> Vec3 {
    [0, 1, 2].map(|r| a[r][0] * v[0] + a[r][1] * v[1] + a[r][2] * v[2])
}

/// `a + b`.
pub fn add(a: &Vec3, b: &Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// `a - b`.
pub fn sub(a: &Vec3, b: &Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// Euclidean norm.
pub fn norm(v: &Vec3) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// The rotation angle of `a^T b`, radians: how far apart two orientations are.
pub fn angle_between(a: &Mat3, b: &Mat3) -> f64 {
    let d = mat_mul(&transpose(a), b);
    let cos = ((d[0][0] + d[1][1] + d[2][2] - 1.0) / 2.0).clamp(-1.0, 1.0);
    cos.acos()
}

/// A rigid pose: where a frame's origin is (metres) and how it is turned, both in a
/// parent frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Origin in the parent frame, metres.
    pub position: Vec3,
    /// Orientation: the columns are the frame's axes in the parent frame.
    pub rotation: Mat3,
}

impl Pose {
    /// The parent frame itself.
    pub const IDENTITY: Pose = Pose {
        position: [0.0; 3],
        rotation: IDENTITY,
    };

    /// A pose at `position` (metres), turned by `yaw` radians about z.
    pub fn from_xyz_yaw(position: Vec3, yaw: f64) -> Pose {
        Pose {
            position,
            rotation: rot_z(yaw),
        }
    }

    /// `self * other`: `other` is given in the frame `self` describes.
    pub fn compose(&self, other: &Pose) -> Pose {
        Pose {
            position: add(&self.position, &mat_vec(&self.rotation, &other.position)),
            rotation: mat_mul(&self.rotation, &other.rotation),
        }
    }

    /// The inverse transform.
    pub fn inverse(&self) -> Pose {
        let rt = transpose(&self.rotation);
        let p = mat_vec(&rt, &self.position);
        Pose {
            position: [-p[0], -p[1], -p[2]],
            rotation: rt,
        }
    }

    /// Moves the origin by `offset`, given in this pose's own axes.
    pub fn translated_local(&self, offset: Vec3) -> Pose {
        self.compose(&Pose {
            position: offset,
            rotation: IDENTITY,
        })
    }

    /// Yaw of the frame's x axis about the parent z, radians.
    pub fn yaw(&self) -> f64 {
        self.rotation[1][0].atan2(self.rotation[0][0])
    }
}
