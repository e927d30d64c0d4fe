//! Gaze toward a place in the room: the turn of each eye, within its
//! turning head, that points it at the place. On a head in the room this
//! is the true direction, so the person standing there is the one looked
//! at (a flat face cannot single anyone out).
//!
//! Angles are in the motors' sense, as the protocol has them: the head's
//! `Hh` and the pupils' horizontal motors positive toward the viewer's
//! left, `Hv` and the vertical ones positive up. A place given to the
//! protocol (`! viewer X Y Z`, X toward the viewer's left) is in
//! [`room`]'s frame once its X is turned round.

use glam::{Quat, Vec3};

/// The head's rotation for its motors `Hh` and `Hv` (degrees): turned
/// about the vertical, then nodded.
pub fn head_rotation(hh: f32, hv: f32) -> Quat {
    // +X is the viewer's right: a turn toward the viewer's left is a
    // negative turn about +Y; up is a negative turn about +X.
    Quat::from_rotation_y(-hh.to_radians()) * Quat::from_rotation_x(-hv.to_radians())
}

/// A place as the protocol gives it (metres, X toward the viewer's left,
/// Y up, Z in front) in the head's right-handed frame.
pub fn room(x: f32, y: f32, z: f32) -> Vec3 {
    Vec3::new(-x, y, z)
}

/// The direction an eye looks along for its turn (degrees, the motors'
/// sense), in the head's frame.
pub fn look(yaw: f32, pitch: f32) -> Vec3 {
    let (yaw, pitch) = (yaw.to_radians(), pitch.to_radians());
    Vec3::new(
        -yaw.sin() * pitch.cos(),
        pitch.sin(),
        yaw.cos() * pitch.cos(),
    )
}

/// The turn of the eye at `eye` (in the head's frame, metres from its
/// centre) of a head at `centre` rotated by `head`, that points it at
/// `target` (the room's frame): horizontal and vertical degrees in the
/// motors' sense, relative to the head.
pub fn eye_turn(head: Quat, centre: Vec3, eye: Vec3, target: Vec3) -> (f32, f32) {
    let at = centre + head * eye;
    let d = head.inverse() * (target - at);
    let yaw = (-d.x).atan2(d.z).to_degrees();
    let pitch = d.y.atan2(d.x.hypot(d.z)).to_degrees();
    (yaw, pitch)
}

/// The angle (degrees) between an eye's look, turned by `turn` in a head
/// rotated by `head`, and the direction from the eye to `target`.
pub fn miss(head: Quat, centre: Vec3, eye: Vec3, turn: (f32, f32), target: Vec3) -> f32 {
    let at = centre + head * eye;
    let (a, b) = (head * look(turn.0, turn.1), target - at);
    // atan2 of the sine and cosine: exact for small angles, where acos
    // of a dot product is not.
    a.cross(b).length().atan2(a.dot(b)).to_degrees()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The left eye: 3.2 cm to the face's left, 2 cm up, on the front.
    const LEFT: Vec3 = Vec3::new(0.032, 0.02, 0.09);

    #[test]
    fn eyes_converge_on_someone_straight_ahead() {
        let head = head_rotation(0.0, 0.0);
        let (yaw, pitch) = eye_turn(head, Vec3::ZERO, LEFT, room(0.0, 0.02, 1.0));
        // The face's left eye turns toward the viewer's left, inward.
        let want = (0.032f32).atan2(0.91).to_degrees();
        assert!(
            (yaw - want).abs() < 1e-3 && pitch.abs() < 1e-3,
            "{yaw} {pitch}"
        );
    }

    #[test]
    fn a_head_turned_to_the_person_leaves_the_eyes_little_to_do() {
        // Someone far to the viewer's left at 30°, level with the eyes.
        let far = 20.0;
        let target = room(
            far * 30f32.to_radians().sin(),
            0.02,
            far * 30f32.to_radians().cos(),
        );
        let (yaw, _) = eye_turn(head_rotation(30.0, 0.0), Vec3::ZERO, LEFT, target);
        assert!(yaw.abs() < 0.2, "{yaw}");
        let (yaw, _) = eye_turn(head_rotation(0.0, 0.0), Vec3::ZERO, LEFT, target);
        let d = target - LEFT;
        let want = (-d.x).atan2(d.z).to_degrees();
        assert!(
            (yaw - want).abs() < 1e-3 && (want - 30.0).abs() < 0.3,
            "{yaw} {want}"
        );
        // Nodding up to someone above.
        let above = room(0.0, 2.0, 2.0);
        let (_, pitch) = eye_turn(head_rotation(0.0, 0.0), Vec3::ZERO, LEFT, above);
        assert!(pitch > 40.0, "{pitch}");
    }

    #[test]
    fn the_turn_points_the_eye_at_the_place_from_any_pose() {
        let places = [
            room(0.0, 0.0, 1.5),
            room(-1.0, 0.3, 2.0),
            room(1.2, -0.4, 1.0),
            room(0.3, 1.0, 3.0),
            room(-2.0, 0.0, 1.0),
        ];
        for (hh, hv) in [(0.0, 0.0), (25.0, -10.0), (-35.0, 15.0)] {
            let head = head_rotation(hh, hv);
            let centre = Vec3::new(0.0, 1.6, 0.0);
            for p in places {
                let target = p + centre;
                let turn = eye_turn(head, centre, LEFT, target);
                let m = miss(head, centre, LEFT, turn, target);
                assert!(m < 0.01, "head {hh} {hv}, place {p}: misses by {m}°");
            }
        }
    }

    #[test]
    fn the_head_turns_as_the_motors_say() {
        // Hh positive turns the face toward the viewer's left (−X).
        let front = head_rotation(30.0, 0.0) * Vec3::Z;
        assert!(front.x < -0.49 && front.x > -0.51, "{front}");
        let up = head_rotation(0.0, 20.0) * Vec3::Z;
        assert!(up.y > 0.34, "{up}");
        assert!((look(10.0, 0.0) - head_rotation(10.0, 0.0) * Vec3::Z).length() < 1e-6);
    }
}
